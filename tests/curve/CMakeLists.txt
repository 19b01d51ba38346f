# CURVE across the real executables: mimic-keygen's keys, then mimic-learner, mimic-actor,
# mimic-replay and mimic-evaluator with their CURVE flags and config-file keys.
mimic_test(curve_process_test SOURCES curve_process_test.cc LIBS mimic_storage mimic_transport mimic_proto)
target_compile_definitions(curve_process_test PRIVATE
                           MIMIC_KEYGEN_BIN="$<TARGET_FILE:mimic-keygen>"
                           MIMIC_LEARNER_BIN="$<TARGET_FILE:mimic-learner>"
                           MIMIC_ACTOR_BIN="$<TARGET_FILE:mimic-actor>"
                           MIMIC_REPLAY_BIN="$<TARGET_FILE:mimic-replay>"
                           MIMIC_EVALUATOR_BIN="$<TARGET_FILE:mimic-evaluator>")
add_dependencies(curve_process_test mimic-keygen mimic-learner mimic-actor mimic-replay mimic-evaluator)
