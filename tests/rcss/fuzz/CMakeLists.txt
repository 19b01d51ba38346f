# libFuzzer target for the rcss codec: every parser on arbitrary bytes, and write/parse stability
# of whatever parses. Needs clang; configure with -DMIMIC_BUILD_FUZZERS=ON, run e.g.
#   build/tests/rcss/fuzz/rcss_fuzz -max_total_time=60 tests/rcss/fuzz/corpus
# The codec sources are compiled in here so that they carry the fuzzer's coverage instrumentation.
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(WARNING "MIMIC_BUILD_FUZZERS needs clang; skipping rcss_fuzz")
  return()
endif()
file(GLOB rcss_sources CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/common/rcss/*.cc)
add_executable(rcss_fuzz rcss_fuzz.cc ${rcss_sources})
target_compile_options(rcss_fuzz PRIVATE -fsanitize=fuzzer,address,undefined)
target_link_options(rcss_fuzz PRIVATE -fsanitize=fuzzer,address,undefined)
target_link_libraries(rcss_fuzz PRIVATE mimic_soccer mimic_core)
