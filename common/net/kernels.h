// Which kernels the network code runs here, for the daemons' start log (event=cpu) and the
// benchmarks' header: the GEMM's, chosen at run time for the CPU (gemm.h), and the single-state
// inference paths', chosen when compiling (single_state.h).
#pragma once

#include <string>

namespace mimic::net {

// gemm=avx512 single_state_bf16=avx512 single_state_int8=avx512-vnni (plus the GEMM's note on
// MIMIC_GEMM when it was not followed).
std::string DescribeKernels();

}  // namespace mimic::net
