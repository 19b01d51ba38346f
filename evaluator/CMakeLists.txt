# evaluator: the evaluation loop and its arena (library mimic_evaluation), the daemon mode with its
# reports and pictures (library mimic_evaluator), and the mimic-evaluator executable.
add_library(mimic_evaluation evaluation.cc arena.cc)
target_link_libraries(mimic_evaluation PUBLIC mimic_env mimic_world mimic_policies fmt::fmt)
add_library(mimic_evaluator daemon.cc report.cc svg.cc)
target_link_libraries(mimic_evaluator PUBLIC mimic_evaluation mimic_policies mimic_storage mimic_transport mimic_proto
                      spdlog::spdlog PRIVATE nlohmann_json::nlohmann_json)
add_executable(mimic-evaluator main.cc)
target_link_libraries(mimic-evaluator PRIVATE mimic_evaluator CLI11::CLI11 spdlog::spdlog)
