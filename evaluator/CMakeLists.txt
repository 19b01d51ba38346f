# evaluator: the evaluation loop, the daemon mode with its reports and pictures (library), and
# the thin mimic-evaluator executable.
add_library(mimic_evaluator evaluation.cc daemon.cc report.cc svg.cc)
target_link_libraries(mimic_evaluator PUBLIC mimic_metrics mimic_env mimic_world mimic_policies mimic_storage
                      mimic_transport mimic_proto spdlog::spdlog fmt::fmt
                      PRIVATE nlohmann_json::nlohmann_json)
add_executable(mimic-evaluator main.cc)
target_link_libraries(mimic-evaluator PRIVATE mimic_evaluator CLI11::CLI11 spdlog::spdlog)
mimic_executable_version(mimic-evaluator)
