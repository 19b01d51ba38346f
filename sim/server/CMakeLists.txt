# server: Match (rcssserver's protocol over the core) and the UDP transport; mimic-server is thin.
add_library(mimic_server match.cc udp_server.cc)
target_link_libraries(mimic_server PUBLIC mimic_sim mimic_rcss spdlog::spdlog)
add_executable(mimic-server main.cc)
target_link_libraries(mimic-server PRIVATE mimic_server mimic_core)
