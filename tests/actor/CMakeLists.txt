mimic_test(actor_test SOURCES actor_test.cc dagger_test.cc delivery_timers_test.cc fake_learner.cc
           rollout_labels_test.cc
           LIBS mimic_actor)
# The executables themselves, run as child processes against the fake learner.
mimic_test(actor_process_test SOURCES process_test.cc fake_learner.cc LIBS mimic_actor)
target_compile_definitions(actor_process_test PRIVATE MIMIC_ACTOR_BIN="$<TARGET_FILE:mimic-actor>"
                                                      MIMIC_REPLAY_BIN="$<TARGET_FILE:mimic-replay>")
add_dependencies(actor_process_test mimic-actor mimic-replay)
# A recording (mimic-actor --record against a live mimic-learner) replayed by mimic-replay into a
# fresh mimic-learner gives the same dataset log.
mimic_test(actor_replay_into_learner_test SOURCES replay_into_learner_test.cc LIBS mimic_actor)
target_compile_definitions(actor_replay_into_learner_test PRIVATE
                           MIMIC_ACTOR_BIN="$<TARGET_FILE:mimic-actor>"
                           MIMIC_REPLAY_BIN="$<TARGET_FILE:mimic-replay>"
                           MIMIC_LEARNER_BIN="$<TARGET_FILE:mimic-learner>")
add_dependencies(actor_replay_into_learner_test mimic-actor mimic-replay mimic-learner)
# Actors against the real learner: ids assigned by the learner, sessions that keep one id to one
# process.
mimic_test(actor_learner_test SOURCES actor_learner_test.cc LIBS mimic_actor)
target_compile_definitions(actor_learner_test PRIVATE MIMIC_ACTOR_BIN="$<TARGET_FILE:mimic-actor>"
                                                      MIMIC_LEARNER_BIN="$<TARGET_FILE:mimic-learner>")
add_dependencies(actor_learner_test mimic-actor mimic-learner)
