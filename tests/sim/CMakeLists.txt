mimic_test(sim_test SOURCES physics_test.cc world_test.cc referee_test.cc params_test.cc LIBS mimic_sim)
