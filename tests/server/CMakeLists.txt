mimic_test(server_test SOURCES udp_server_test.cc LIBS mimic_server mimic_storage)
