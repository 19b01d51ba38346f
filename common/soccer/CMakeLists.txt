# soccer: the game's vocabulary shared by the simulator, the protocol codec and the agents:
# field geometry, server parameters, the physics formulas agents predict the server with, and
# the one Side, PlayMode, Card and BallPosition. Pure: core only.
add_library(mimic_soccer play_mode.cc server_params.cc player_params.cc player_types.cc)
target_link_libraries(mimic_soccer PUBLIC mimic_core)
