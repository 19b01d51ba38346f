# deploy/run-local.sh itself, on a tiny run with the binaries of this build.
add_test(NAME deploy.run_local
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/run_local_test.sh ${CMAKE_BINARY_DIR}
         WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
set_tests_properties(deploy.run_local PROPERTIES TIMEOUT 300)

# deploy/reproduce.sh --quick: every table's rows, both protocols, two seeds (a few minutes).
add_test(NAME deploy.reproduce_quick
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/reproduce_test.sh ${CMAKE_BINARY_DIR}
         WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
set_tests_properties(deploy.reproduce_quick PROPERTIES TIMEOUT 900 PROCESSORS 2)

# deploy/dagger.sh --quick (one seed, both arms), then a learner and an actor killed mid-round.
add_test(NAME deploy.dagger
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/dagger_test.sh ${CMAKE_BINARY_DIR}
         WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
set_tests_properties(deploy.dagger PROPERTIES TIMEOUT 600 PROCESSORS 2)

# Every binary's --version, --help, and exit 2 for a misspelt flag, a missing or misspelt config.
add_test(NAME deploy.command_line
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/command_line_test.sh ${CMAKE_BINARY_DIR}
                 ${PROJECT_VERSION}
         WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
set_tests_properties(deploy.command_line PROPERTIES TIMEOUT 120)

# One mimic-server reused by two evaluator runs: the first run's (bye)s free its slots.
add_test(NAME deploy.server_reuse
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/server_reuse_test.sh ${CMAKE_BINARY_DIR}
         WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
set_tests_properties(deploy.server_reuse PROPERTIES TIMEOUT 300)

# Debian's prometheus scrapes a short run of learner, actors and evaluator (--metrics) with
# deploy/prometheus/prometheus.yml; its HTTP API agrees with the learner's own tuple count.
add_test(NAME deploy.prometheus
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/prometheus_test.sh ${CMAKE_BINARY_DIR}
         WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
set_tests_properties(deploy.prometheus PROPERTIES TIMEOUT 300 SKIP_RETURN_CODE 77)

# deploy/improve.sh --quick: behaviour cloning, then the improvement mode (one actor), the table.
add_test(NAME deploy.improve
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/improve_test.sh ${CMAKE_BINARY_DIR}
         WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
set_tests_properties(deploy.improve PROPERTIES TIMEOUT 300 PROCESSORS 2)

# deploy/shots.py over a short evaluation's game logs agrees with the evaluator's counts.
add_test(NAME deploy.shots
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/shots_test.sh ${CMAKE_BINARY_DIR}
         WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
set_tests_properties(deploy.shots PROPERTIES TIMEOUT 120)
