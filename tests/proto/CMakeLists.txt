mimic_test(proto_test SOURCES codec_test.cc LIBS mimic_proto)
