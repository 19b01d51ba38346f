mimic_test(core_test SOURCES logging_test.cc LIBS mimic_core)
