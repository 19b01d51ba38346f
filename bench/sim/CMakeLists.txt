add_executable(sim_bench sim_bench.cc)
target_link_libraries(sim_bench PRIVATE mimic_sim benchmark::benchmark)
