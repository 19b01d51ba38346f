# mimic_proto: the generated C++ for mimic.proto (messages on the wire and on disk) and the codec
# that encodes and validates them (codec.h), shared by transport and storage.
protobuf_generate_cpp(MIMIC_PROTO_SRCS MIMIC_PROTO_HDRS mimic.proto improve.proto)
add_library(mimic_proto ${MIMIC_PROTO_SRCS} ${MIMIC_PROTO_HDRS} codec.cc)
target_link_libraries(mimic_proto PUBLIC mimic_core protobuf::libprotobuf)
target_include_directories(mimic_proto PUBLIC ${CMAKE_CURRENT_BINARY_DIR} ${PROJECT_BINARY_DIR})
# Generated code is not ours to keep warning-free.
set_source_files_properties(${MIMIC_PROTO_SRCS} PROPERTIES COMPILE_OPTIONS -w)
