# transport: ZeroMQ sockets (the one cppzmq wrapper) and CURVE keys and authentication. The
# messages and their codec are proto/'s; key files are written through common/storage.
add_library(mimic_transport curve.cc snapshot_feed.cc zmq_socket.cc)
target_link_libraries(mimic_transport PUBLIC mimic_core mimic_proto mimic_storage cppzmq)
