# improve: policy improvement from the mimic (docs/IMPROVEMENT.md): PA-DDPG's critic, the policy
# gradient into the mimic network with inverting gradients, MP-DQN for the comparison, replay,
# rewards, exploration.
add_library(mimic_improve action_codec.cc critic.cc exploration.cc mp_dqn.cc pa_ddpg.cc replay.cc reward.cc)
target_link_libraries(mimic_improve PUBLIC mimic_core mimic_soccer mimic_world mimic_features mimic_net
                      Eigen3::Eigen)
