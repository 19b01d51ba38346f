# The transport tests' helpers (scratch folders) are shared, not copied.
add_library(mimic_learner_test_util STATIC learner_test_util.cc)
target_link_libraries(mimic_learner_test_util PUBLIC mimic_learner mimic_testing GTest::gtest)
mimic_test(learner_test
  SOURCES validation_test.cc ingest_test.cc sessions_test.cc end_to_end_test.cc curve_test.cc
          dagger_schedule_test.cc options_test.cc trial_pairer_test.cc improve_checkpoint_test.cc
  LIBS mimic_learner_test_util)
# Runs the real daemon: needs the binary built first.
mimic_test(learner_process_test SOURCES process_test.cc LIBS mimic_learner_test_util)
target_compile_definitions(learner_process_test PRIVATE
                           MIMIC_LEARNER_BINARY="$<TARGET_FILE:mimic-learner>")
add_dependencies(learner_process_test mimic-learner)
# mimic-learner --improve and mimic-actor --improve together (both binaries built first).
mimic_test(learner_improve_process_test SOURCES improve_process_test.cc
           LIBS mimic_learner_test_util mimic_storage)
target_compile_definitions(learner_improve_process_test PRIVATE
                           MIMIC_LEARNER_BINARY="$<TARGET_FILE:mimic-learner>"
                           MIMIC_ACTOR_BINARY="$<TARGET_FILE:mimic-actor>")
add_dependencies(learner_improve_process_test mimic-learner mimic-actor)
