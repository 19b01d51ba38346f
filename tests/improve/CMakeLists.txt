# improve: the critic and the policy update (by hand and by finite differences), inverting
# gradients, replay bounds and sampling, rewards (by hand and on scripted trials), exploration
# (off: the mimic's actions exactly), determinism under a seed; MP-DQN's Q and parameter
# gradients, its mask, its target, its greedy play.
mimic_test(improve_test
  SOURCES critic_test.cc codec_test.cc pa_ddpg_test.cc replay_test.cc reward_test.cc
          exploration_test.cc mp_dqn_test.cc bin_q_test.cc
  LIBS mimic_improve mimic_policies mimic_env)
# The in-process demo twice with one seed: the same lines, every stage (about 6 s).
if(TARGET mimic-improve-demo)
  add_test(NAME improve.demo COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/demo_test.sh $<TARGET_FILE:mimic-improve-demo>
           WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
endif()
