# mimic-env-bench: embedded HFO trial steps/s with each policy and feature extraction every step.
add_executable(mimic-env-bench env_bench.cc)
target_link_libraries(mimic-env-bench PRIVATE mimic_env mimic_features mimic_policies mimic_net
                                              mimic_proto CLI11::CLI11)
