# tools/improve: mimic-improve-demo, the improvement mode in one process (docs/IMPROVEMENT.md).
add_executable(mimic-improve-demo improve_demo.cc demo_parts.cc gradient_check.cc mp_dqn_arm.cc)
target_link_libraries(mimic-improve-demo PRIVATE mimic_improve mimic_env mimic_policies mimic_net
                      CLI11::CLI11)
# mimic-rollout-check: policy improvement by rollouts in forks of the simulator, measured.
add_executable(mimic-rollout-check rollout_check.cc)
target_link_libraries(mimic-rollout-check PRIVATE mimic_rollout mimic_env mimic_policies CLI11::CLI11)
