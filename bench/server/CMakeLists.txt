add_executable(synch_client synch_client.cc)
add_executable(see_bench see_bench.cc)
target_link_libraries(see_bench PRIVATE mimic_protocol benchmark::benchmark)
