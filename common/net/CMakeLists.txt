# net: the mimic network (unified, separated), dual loss, AdaDelta, trainer, inference, snapshots
# (checksummed with storage's CRC32).
add_library(mimic_net
  adadelta.cc bf16_layer.cc dataset.cc gemm.cc inference.cc loss.cc network.cc single_state.cc
  snapshot.cc spec.cc team.cc tensor_io.cc trainer.cc)
target_link_libraries(mimic_net PUBLIC mimic_core mimic_world mimic_proto mimic_storage
                      Threads::Threads)
# -fno-math-errno lets the optimizer's sqrt vectorise; it changes no result. -O3 fully unrolls the
# GEMM tile kernels (gemm.cc) and the single-state kernels so their accumulators stay in registers.
target_compile_options(mimic_net PRIVATE -fno-math-errno)
set_source_files_properties(gemm.cc bf16_layer.cc single_state.cc PROPERTIES COMPILE_OPTIONS -O3)
