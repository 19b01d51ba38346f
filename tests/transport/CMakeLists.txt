mimic_test(transport_test
  SOURCES atomic_file_test.cc codec_test.cc curve_test.cc dataset_log_test.cc record_file_test.cc
          zmq_socket_test.cc test_util.cc
  LIBS mimic_transport)
mimic_test(transport_alloc_test SOURCES alloc_test.cc test_util.cc LIBS mimic_transport)
