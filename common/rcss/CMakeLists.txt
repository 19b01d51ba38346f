# rcss: the rcssserver protocol codec (s-expressions, player and trainer commands, server messages).
# Pure: no sockets, threads or log sinks; used by mimic-server and by the agents' UDP client.
add_library(mimic_rcss
  enums.cc
  errors.cc
  numbers.cc
  player_commands.cc
  body_parse.cc
  server_messages_parse.cc
  server_messages_write.cc
  see_parse.cc
  sexp.cc
  trainer_commands.cc)
target_link_libraries(mimic_rcss PUBLIC mimic_core mimic_soccer)
