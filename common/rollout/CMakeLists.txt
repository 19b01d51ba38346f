# rollout: policy improvement by rollouts in forks of the embedded simulator (docs/IMPROVEMENT.md
# "Policy improvement by rollouts"): candidates around a base action, each played out by the
# base policy, compared on common random numbers.
add_library(mimic_rollout rollout.cc)
target_link_libraries(mimic_rollout PUBLIC mimic_env mimic_improve mimic_world mimic_core)
