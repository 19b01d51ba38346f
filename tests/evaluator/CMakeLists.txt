mimic_test(evaluator_test SOURCES daemon_test.cc LIBS mimic_evaluator mimic_net nlohmann_json::nlohmann_json)
