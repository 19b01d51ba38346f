// The tile kernels of each instruction set (private to gemm*.cc). Each file that defines one is
// compiled for its extensions only (common/net/CMakeLists.txt), and gemm.cc calls it only on a CPU
// that has them. Those files define nothing but these functions and their own anonymous helpers,
// so no inline function compiled with wider vectors can be picked by the linker for other callers.
#pragma once

#include <cstddef>

#include "common/net/gemm.h"

namespace mimic::net::gemm::internal {

void ComputeTileAvx512(const Operands& ops, int i0, int mi, int j0, int nj, float* dst,
                       ptrdiff_t ldd);
void ComputeTileAvx2(const Operands& ops, int i0, int mi, int j0, int nj, float* dst,
                     ptrdiff_t ldd);

}  // namespace mimic::net::gemm::internal
