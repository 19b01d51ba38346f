#include "common/net/kernels.h"

#include "common/net/gemm.h"
#include "common/net/single_state.h"

namespace mimic::net {

std::string DescribeKernels() {
  return gemm::DescribePath() + " single_state_bf16=" + SingleStateNet::Bf16Kernel() +
         " single_state_int8=" + SingleStateNet::Int8Kernel();
}

}  // namespace mimic::net
