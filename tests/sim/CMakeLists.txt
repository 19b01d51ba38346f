mimic_test(sim_test SOURCES world_test.cc referee_test.cc noise_model_test.cc noise_model_movement_test.cc LIBS mimic_sim)
