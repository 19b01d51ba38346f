mimic_test(transport_test SOURCES curve_test.cc zmq_socket_test.cc LIBS mimic_transport)
