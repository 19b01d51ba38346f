# core: Status/Result, geometry, the seeded Rng, hashing, the clock seam, the CPU it runs on, log
# setup, shutdown signals.
add_library(mimic_core clock.cc cpu.cc status.cc logging.cc signals.cc)
target_link_libraries(mimic_core PUBLIC spdlog::spdlog Threads::Threads)
