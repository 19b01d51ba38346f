mimic_test(soccer_test SOURCES physics_test.cc server_params_test.cc play_mode_test.cc player_types_test.cc LIBS mimic_soccer)
