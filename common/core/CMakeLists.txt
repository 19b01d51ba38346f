# core: Status/Result, geometry, the seeded Rng, hashing, log setup, shutdown signals.
add_library(mimic_core status.cc logging.cc signals.cc)
target_link_libraries(mimic_core PUBLIC spdlog::spdlog Threads::Threads)
