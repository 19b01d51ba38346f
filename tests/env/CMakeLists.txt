mimic_test(env_test SOURCES trial_referee_test.cc trial_referee_placement_test.cc command_layer_test.cc environment_test.cc task_test.cc
           hfo_messages_test.cc world_model_test.cc
           LIBS mimic_env mimic_policies mimic_server mimic_evaluator mimic_launch)
