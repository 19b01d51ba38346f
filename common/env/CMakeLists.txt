# env: the HFO environment: trial rules, the command layer, the embedded and UDP
# implementations, and the tasks (names, features, per-trial seeds, building their environment).
add_library(mimic_env command_layer.cc trial_referee.cc observe.cc world_model.cc embedded_environment.cc
            rcss_client.cc rcss_environment.cc rcss_player_environment.cc hfo_messages.cc task.cc task_environment.cc proto_enums.cc)
target_link_libraries(mimic_env PUBLIC mimic_sim mimic_protocol mimic_rcss mimic_policies
                      mimic_features mimic_world mimic_soccer mimic_proto mimic_core
                      spdlog::spdlog)
