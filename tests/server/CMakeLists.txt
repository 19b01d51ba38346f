mimic_test(server_test SOURCES trace_replay_test.cc match_test.cc udp_server_test.cc LIBS mimic_server)
