# server: mimic-server, the UDP adapter speaking the rcssserver protocol over the simulator core.
add_library(mimic_server match.cc)
target_link_libraries(mimic_server PUBLIC mimic_sim mimic_rcss)
