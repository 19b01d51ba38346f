mimic_test(core_test SOURCES cpu_test.cc logging_test.cc LIBS mimic_core)
