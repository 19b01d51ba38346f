# actor: the collection loop, batching, delivery to the learner and recorded streams (library),
# and the thin executables mimic-actor and mimic-replay.
add_library(mimic_actor actor.cc batcher.cc collector.cc delivery.cc hello.cc improving.cc
            recorded_stream.cc replay.cc)
target_link_libraries(mimic_actor PUBLIC mimic_rollout mimic_improve mimic_metrics mimic_env mimic_policies mimic_features mimic_storage
                      mimic_transport mimic_proto mimic_core spdlog::spdlog fmt::fmt)
add_executable(mimic-actor main.cc)
target_link_libraries(mimic-actor PRIVATE mimic_actor CLI11::CLI11)
mimic_executable_version(mimic-actor)
add_executable(mimic-replay replay_main.cc)
target_link_libraries(mimic-replay PRIVATE mimic_actor CLI11::CLI11)
mimic_executable_version(mimic-replay)
