# protocol: the rcssserver 19 protocol over the simulator core, without sockets: Match (datagram
# texts in, replies and each cycle's messages out) and the observations it sends, which the
# embedded environment builds too; a cycle's messages (cycle_messages.cc), the kick-off's work (kick_off.cc), the parameter messages
# (param_messages.cc), the visual sensor (visual.h), the online coaches (online_coach.cc), and the
# game log, text log and monitor formats (game_log.h).
add_library(mimic_protocol match.cc cycle_messages.cc kick_off.cc param_messages.cc observation.cc game_log.cc online_coach.cc visual.cc)
target_link_libraries(mimic_protocol PUBLIC mimic_sim mimic_rcss)
