# net: the mimic network (unified, separated), dual loss, AdaDelta, trainer, inference, snapshots.
add_library(mimic_net
  adadelta.cc dataset.cc inference.cc loss.cc network.cc snapshot.cc spec.cc team.cc tensor_io.cc
  trainer.cc)
target_link_libraries(mimic_net PUBLIC mimic_core mimic_world mimic_proto Threads::Threads
                      PRIVATE Eigen3::Eigen ZLIB::ZLIB)
# Eigen stays single-threaded (the Team splits the work) and keeps its product blocks on the stack
# (up to 4 MiB), so a training step never reaches the heap. -fno-math-errno lets the optimizer's
# sqrt vectorise; it changes no result.
target_compile_definitions(mimic_net PRIVATE EIGEN_DONT_PARALLELIZE
                                             EIGEN_STACK_ALLOCATION_LIMIT=4194304)
target_compile_options(mimic_net PRIVATE -fno-math-errno)
# GCC 12 reports Eigen's AVX-512 _mm512_undefined_ps() as possibly uninitialised (a false positive).
set_source_files_properties(network.cc PROPERTIES COMPILE_OPTIONS -Wno-maybe-uninitialized)
