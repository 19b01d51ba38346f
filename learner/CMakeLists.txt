# learner: ingest (validation, sessions and sequence windows, dedupe, dataset log, acks), training
# (trainer, snapshots, checkpoints), the dataset's capacity, the state folder that holds their
# files, and the thin mimic-learner executable.
add_library(mimic_learner
  options.cc capacity.cc validation.cc sessions.cc state_folder.cc ingest.cc ingest_replies.cc training.cc learner.cc
  huge_pages.cc improve_checkpoint.cc improvement.cc trial_pairer.cc)
target_link_libraries(mimic_learner PUBLIC mimic_improve mimic_metrics mimic_env mimic_storage mimic_transport mimic_net mimic_features
                      mimic_world mimic_core mimic_proto nlohmann_json::nlohmann_json
                      PRIVATE spdlog::spdlog)
add_executable(mimic-learner main.cc)
target_link_libraries(mimic-learner PRIVATE mimic_learner CLI11::CLI11 spdlog::spdlog)
mimic_executable_version(mimic-learner)
