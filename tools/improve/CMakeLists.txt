# tools/improve: mimic-improve-demo, the improvement mode in one process (docs/IMPROVEMENT.md), and
# mimic-rollout-check, policy improvement by rollouts in forks of the simulator, measured. Both
# count trial outcomes with the demo's pieces (demo_parts.h: Score, Count).
add_library(mimic_improve_demo_parts STATIC demo_parts.cc)
target_link_libraries(mimic_improve_demo_parts PUBLIC mimic_improve mimic_env mimic_policies mimic_net)
add_executable(mimic-improve-demo improve_demo.cc gradient_check.cc mp_dqn_arm.cc)
target_link_libraries(mimic-improve-demo PRIVATE mimic_improve_demo_parts CLI11::CLI11)
add_executable(mimic-rollout-check rollout_check.cc)
target_link_libraries(mimic-rollout-check PRIVATE mimic_improve_demo_parts mimic_rollout CLI11::CLI11)
