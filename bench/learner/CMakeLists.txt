# Learner ingest throughput: N actor-like senders over TCP loopback into an in-process learner.
add_executable(learner_ingest_bench ingest_bench.cc)
target_link_libraries(learner_ingest_bench PRIVATE mimic_learner CLI11::CLI11 spdlog::spdlog
                      Threads::Threads)
