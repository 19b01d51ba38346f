mimic_test(storage_test
  SOURCES atomic_file_test.cc dataset_log_recovery_test.cc dataset_log_test.cc json_lines_test.cc record_file_test.cc record_file_faults_test.cc
  LIBS mimic_storage)
mimic_test(storage_alloc_test SOURCES alloc_test.cc LIBS mimic_storage)
