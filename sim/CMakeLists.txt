# sim: the pure simulator core (no codec, sockets, files, threads or clocks): core and the
# game's vocabulary only. tests/layering checks that it stays so.
add_library(mimic_sim world.cc player_commands.cc trainer.cc movement.cc referee.cc set_plays.cc)
target_link_libraries(mimic_sim PUBLIC mimic_core mimic_soccer)
