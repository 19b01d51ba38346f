mimic_test(actor_test SOURCES actor_test.cc fake_learner.cc LIBS mimic_actor)
