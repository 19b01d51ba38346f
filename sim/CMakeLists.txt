# sim: the pure simulator core (no sockets, files, threads or clocks).
add_library(mimic_sim params.cc play_mode.cc world.cc referee.cc observation.cc)
target_link_libraries(mimic_sim PUBLIC mimic_core mimic_rcss)
