mimic_test(policies_test
  SOURCES motion_test.cc deterministic_teacher_test.cc stochastic_teacher_test.cc
          helios_teacher_test.cc keeper_test.cc
          mimic_policy_test.cc
  LIBS mimic_policies mimic_env)
# Counts heap allocations process-wide, so it gets a binary of its own.
mimic_test(policies_alloc_test SOURCES mimic_policy_alloc_test.cc ../net/malloc_counter.cc
  LIBS mimic_policies)
