# The mimic_hfo module from Python (tests/python/hfo_test.py), with Debian's python3 and numpy.
if(TARGET mimic_hfo)
  add_test(NAME python.hfo
           COMMAND ${CMAKE_COMMAND} -E env PYTHONPATH=$<TARGET_FILE_DIR:mimic_hfo>
                   MIMIC_SERVER_BIN=$<TARGET_FILE:mimic-server>
                   MIMIC_LEARNER_BIN=$<TARGET_FILE:mimic-learner>
                   MIMIC_ACTOR_BIN=$<TARGET_FILE:mimic-actor>
                   /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/hfo_test.py
           WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
  set_tests_properties(python.hfo PROPERTIES TIMEOUT 300)
endif()
