# The HFO-style launcher end to end (tests/hfo/launcher_test.py): mimic-hfo with mimic-server, its
# trainer and keeper NPC, and a Python agent (mimic_hfo) on both tasks; the options it refuses.
if(TARGET mimic_hfo AND TARGET mimic-hfo-trainer)
  add_test(NAME hfo.launcher
           COMMAND ${CMAKE_COMMAND} -E env PYTHONPATH=$<TARGET_FILE_DIR:mimic_hfo>
                   MIMIC_HFO_LAUNCHER=${CMAKE_BINARY_DIR}/hfo/mimic-hfo
                   MIMIC_SERVER_BIN=$<TARGET_FILE:mimic-server>
                   MIMIC_HFO_TRAINER_BIN=$<TARGET_FILE:mimic-hfo-trainer>
                   MIMIC_HFO_NPC_BIN=$<TARGET_FILE:mimic-hfo-npc>
                   /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/launcher_test.py
           WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
  set_tests_properties(hfo.launcher PROPERTIES TIMEOUT 300)
endif()
