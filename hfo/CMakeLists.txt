# hfo: the HFO-style launcher (mimic-hfo, a Python 3 script like bin/HFO) and the two processes it
# starts beside mimic-server: the trainer (mimic-hfo-trainer) and the keeper NPC (mimic-hfo-npc).
add_library(mimic_launch trainer.cc)
target_link_libraries(mimic_launch PUBLIC mimic_env spdlog::spdlog)
add_executable(mimic-hfo-trainer trainer_main.cc)
target_link_libraries(mimic-hfo-trainer PRIVATE mimic_launch CLI11::CLI11 spdlog::spdlog)
mimic_executable_version(mimic-hfo-trainer)
add_executable(mimic-hfo-npc npc_main.cc)
target_link_libraries(mimic-hfo-npc PRIVATE mimic_env mimic_policies CLI11::CLI11 spdlog::spdlog)
mimic_executable_version(mimic-hfo-npc)
# The launcher, beside the binaries it starts (build/hfo/, and bin/ once installed).
configure_file(mimic-hfo ${CMAKE_CURRENT_BINARY_DIR}/mimic-hfo COPYONLY)
