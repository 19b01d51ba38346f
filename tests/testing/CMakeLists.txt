# mimic_testing: what the suites share (tests/testing/*.h): EXPECT_OK/ASSERT_OK, scratch folders
# and files, free ports, transitions and batches, a tiny snapshot, captured log lines (spdlog comes
# with mimic_core), and scenario builders (scenarios.h is header-only so the benchmarks use it too).
add_library(mimic_testing files.cc ports.cc log_capture.cc)
target_link_libraries(mimic_testing PUBLIC GTest::gtest mimic_proto mimic_net mimic_transport mimic_core)
