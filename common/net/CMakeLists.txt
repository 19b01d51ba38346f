# net: the mimic network (unified, separated), dual loss, AdaDelta, trainer, inference, snapshots
# (checksummed with storage's CRC32). It reads one feature, the goal centre's angle, for the kick
# direction's goal frame (features' index header).
add_library(mimic_net
  adadelta.cc bf16_layer.cc dataset.cc gemm.cc inference.cc kernels.cc loss.cc network.cc
  single_state.cc snapshot.cc spec.cc team.cc tensor_io.cc trainer.cc)
target_link_libraries(mimic_net PUBLIC mimic_core mimic_world mimic_features mimic_proto mimic_storage
                      Threads::Threads)
# -fno-math-errno lets the optimizer's sqrt vectorise, -fno-trapping-math its selects (the leaky
# gradient's, without AVX-512's masks: on x86-64-v3 they became branches); neither changes a
# result. -O3 fully unrolls the GEMM tile kernels and the single-state kernels so their
# accumulators stay in registers.
target_compile_options(mimic_net PRIVATE -fno-math-errno -fno-trapping-math)
set_source_files_properties(gemm.cc bf16_layer.cc single_state.cc PROPERTIES COMPILE_OPTIONS -O3)
# On x86-64 the GEMM's AVX2 and AVX-512 kernels are built whatever -march says, each file for its
# own extensions only, and gemm.cc picks one for the CPU it runs on (gemm.h).
if(CMAKE_SYSTEM_PROCESSOR MATCHES "^(x86_64|AMD64|amd64)$")
  target_sources(mimic_net PRIVATE gemm_avx2.cc gemm_avx512.cc)
  target_compile_definitions(mimic_net PRIVATE MIMIC_GEMM_X86=1)
  set_source_files_properties(gemm_avx2.cc PROPERTIES COMPILE_OPTIONS "-O3;-mavx2;-mfma")
  set_source_files_properties(gemm_avx512.cc PROPERTIES COMPILE_OPTIONS
                              "-O3;-mavx2;-mfma;-mavx512f;-mavx512bw;-mavx512vl;-mavx512dq")
endif()
