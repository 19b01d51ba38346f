# mimic_proto: the generated C++ for mimic.proto (messages on the wire and on disk).
protobuf_generate_cpp(MIMIC_PROTO_SRCS MIMIC_PROTO_HDRS mimic.proto)
add_library(mimic_proto ${MIMIC_PROTO_SRCS} ${MIMIC_PROTO_HDRS})
target_link_libraries(mimic_proto PUBLIC protobuf::libprotobuf)
target_include_directories(mimic_proto PUBLIC ${CMAKE_CURRENT_BINARY_DIR} ${PROJECT_BINARY_DIR})
# Generated code is not ours to keep warning-free.
target_compile_options(mimic_proto PRIVATE -w)
