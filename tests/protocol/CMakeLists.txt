mimic_test(protocol_test SOURCES trace_replay_test.cc match_test.cc finite_output_test.cc game_log_test.cc hearing_test.cc online_coach_test.cc see_replay_test.cc visual_test.cc LIBS mimic_protocol)
