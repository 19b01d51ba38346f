mimic_test(evaluator_test SOURCES daemon_test.cc curve_test.cc LIBS mimic_evaluator mimic_net mimic_server
           nlohmann_json::nlohmann_json)
# The executable itself, run as a child process.
mimic_test(evaluator_process_test SOURCES process_test.cc LIBS mimic_net mimic_transport)
target_compile_definitions(evaluator_process_test PRIVATE MIMIC_EVALUATOR_BIN="$<TARGET_FILE:mimic-evaluator>")
add_dependencies(evaluator_process_test mimic-evaluator)
