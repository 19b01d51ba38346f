# metrics: a daemon's counters in Prometheus's text format over HTTP (--metrics HOST:PORT).
find_package(prometheus-cpp CONFIG REQUIRED)
add_library(mimic_metrics metrics.cc)
target_link_libraries(mimic_metrics PUBLIC mimic_core PRIVATE prometheus-cpp::pull prometheus-cpp::core)
