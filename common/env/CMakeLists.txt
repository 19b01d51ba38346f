# env: the HFO environment (trial rules, command layer, embedded and UDP implementations).
add_library(mimic_env command_layer.cc trial_referee.cc observe.cc embedded_environment.cc rcss_client.cc rcss_environment.cc)
target_link_libraries(mimic_env PUBLIC mimic_sim mimic_protocol mimic_rcss mimic_world mimic_soccer mimic_core spdlog::spdlog)
