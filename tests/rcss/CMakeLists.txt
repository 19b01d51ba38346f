# rcss codec suites: tokenizer, numbers, player / trainer commands, server messages, mutation test.
mimic_test(rcss_test
  SOURCES sexp_test.cc numbers_test.cc player_commands_test.cc trainer_commands_test.cc
          server_messages_test.cc mutation_test.cc speed_test.cc
  LIBS mimic_rcss)

if(MIMIC_BUILD_FUZZERS)
  add_subdirectory(fuzz)
endif()
