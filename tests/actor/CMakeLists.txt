mimic_test(actor_test SOURCES actor_test.cc delivery_timers_test.cc fake_learner.cc LIBS mimic_actor)
# The executables themselves, run as child processes against the fake learner.
mimic_test(actor_process_test SOURCES process_test.cc fake_learner.cc LIBS mimic_actor)
target_compile_definitions(actor_process_test PRIVATE MIMIC_ACTOR_BIN="$<TARGET_FILE:mimic-actor>"
                                                      MIMIC_REPLAY_BIN="$<TARGET_FILE:mimic-replay>")
add_dependencies(actor_process_test mimic-actor mimic-replay)
