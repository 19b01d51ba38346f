# mimic-server's game logs and monitor stream against rcssserver 19.0.0's (parity_test.sh).
add_test(NAME gamelog.rcss19_parity
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/parity_test.sh $<TARGET_FILE:mimic-server>)
set_tests_properties(gamelog.rcss19_parity PROPERTIES TIMEOUT 120)
