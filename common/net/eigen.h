// Private to common/net's .cc files: the Eigen views every pass uses. Public headers stay free of
// Eigen so users of mimic_net do not compile it. CMakeLists.txt sets the Eigen configuration
// (no OpenMP; large stack-allocation limit so products never reach the heap).
#pragma once

#include <Eigen/Core>

namespace mimic::net {

using Stride = Eigen::OuterStride<>;
using MatrixMap = Eigen::Map<Eigen::MatrixXf, Eigen::Unaligned, Stride>;
using ConstMatrixMap = Eigen::Map<const Eigen::MatrixXf, Eigen::Unaligned, Stride>;
using VectorMap = Eigen::Map<Eigen::VectorXf>;
using ConstVectorMap = Eigen::Map<const Eigen::VectorXf>;

}  // namespace mimic::net
