# evaluator: the evaluation loop (library) and the mimic-evaluator executable.
add_library(mimic_evaluation evaluation.cc)
target_link_libraries(mimic_evaluation PUBLIC mimic_env mimic_world fmt::fmt)
add_executable(mimic-evaluator main.cc)
target_link_libraries(mimic-evaluator PRIVATE mimic_evaluation mimic_policies CLI11::CLI11 spdlog::spdlog)
