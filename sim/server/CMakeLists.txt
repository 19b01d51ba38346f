# server: the UDP transport around Match (sim/protocol); mimic-server is thin.
add_library(mimic_server udp_server.cc udp_send.cc game_log_files.cc)
target_link_libraries(mimic_server PUBLIC mimic_protocol spdlog::spdlog)
add_executable(mimic-server main.cc)
target_link_libraries(mimic-server PRIVATE mimic_server mimic_core)
mimic_executable_version(mimic-server)
