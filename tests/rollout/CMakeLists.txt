# rollout: perturbations, shots and the other actions as candidates; common random numbers (equal
# candidates score alike, the base wins ties); wasted steps lose to the base; determinism.
mimic_test(rollout_test
  SOURCES rollout_test.cc
  LIBS mimic_rollout mimic_policies mimic_env)
