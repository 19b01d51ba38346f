mimic_test(policies_test
  SOURCES motion_test.cc deterministic_teacher_test.cc stochastic_teacher_test.cc keeper_test.cc
  LIBS mimic_policies mimic_env)
