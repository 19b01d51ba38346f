add_executable(transport_bench transport_bench.cc)
target_link_libraries(transport_bench PRIVATE mimic_transport benchmark::benchmark Threads::Threads)
