# transport: ZeroMQ sockets, the message codec, CURVE keys, framed record files, the dataset log
# and atomic file replacement, over an injectable file-system seam (Env).
add_library(mimic_transport
  atomic_file.cc coding.cc codec.cc curve.cc dataset_log.cc env.cc fault_env.cc record_file.cc
  zmq_socket.cc)
target_link_libraries(mimic_transport PUBLIC mimic_core mimic_proto cppzmq PRIVATE ZLIB::ZLIB)
