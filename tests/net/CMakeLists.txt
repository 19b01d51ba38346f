# net: GEMM kernels against a plain loop, gradient checks, loss and AdaDelta by hand, snapshots, trainer (learning, determinism,
# resume), inference, the thread team; alloc_test counts heap allocations in steady state.
mimic_test(net_test
  SOURCES adadelta_test.cc bf16_inference_test.cc gemm_test.cc gradient_test.cc inference_test.cc
          int8_inference_test.cc loss_test.cc snapshot_test.cc
          spec_test.cc team_test.cc trainer_test.cc weight_average_test.cc
  LIBS mimic_net)
mimic_test(net_alloc_test SOURCES alloc_test.cc malloc_counter.cc LIBS mimic_net)
