# mimic-net-bench: training samples/s of the mimic networks and the same-run peak GEMM rate.
# bench/net/compare.sh runs it beside the PyTorch peer (../shared/bench/torch_mimic.py).
add_executable(mimic-net-bench net_bench.cc ${PROJECT_SOURCE_DIR}/tests/net/malloc_counter.cc)
target_link_libraries(mimic-net-bench PRIVATE mimic_net Eigen3::Eigen CLI11::CLI11)
target_compile_definitions(mimic-net-bench PRIVATE EIGEN_DONT_PARALLELIZE)
# GCC 12's false positive on Eigen's AVX-512 code (see common/net/CMakeLists.txt).
target_compile_options(mimic-net-bench PRIVATE -Wno-maybe-uninitialized)
