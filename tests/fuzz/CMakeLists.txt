# The fuzzers of the wire envelope (proto/codec.h), a mimic-server session (sim/protocol's Match)
# and the record-file / dataset-log readers (common/storage), with the checks they share
# (checks.h). The rcss codec's fuzzer is tests/rcss/fuzz. bench/fuzz/run.sh builds and runs them
# all; docs/BENCHMARKS.md has a run.
#
# Always built: fuzz_replay_test, which runs the seed corpora and the regressions through the
# same checks in every test run, and fuzz_seeds, which writes the binary seeds.
mimic_test(fuzz_replay_test SOURCES replay_test.cc LIBS mimic_protocol mimic_storage mimic_proto)
add_executable(fuzz_seeds make_seeds.cc)
target_link_libraries(fuzz_seeds PRIVATE mimic_storage mimic_proto)

# The libFuzzer targets need clang (-DMIMIC_BUILD_FUZZERS=ON). The sources under test are
# compiled into each target so that they carry the fuzzer's coverage instrumentation; the
# libraries linked besides (core, protobuf, generated messages) are not instrumented.
if(NOT MIMIC_BUILD_FUZZERS)
  return()
endif()
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(WARNING "MIMIC_BUILD_FUZZERS needs clang; skipping the tests/fuzz targets")
  return()
endif()
function(mimic_fuzzer name)
  cmake_parse_arguments(F "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${F_SOURCES})
  target_compile_options(${name} PRIVATE -fsanitize=fuzzer,address,undefined)
  target_link_options(${name} PRIVATE -fsanitize=fuzzer,address,undefined)
  target_link_libraries(${name} PRIVATE ${F_LIBS})
endfunction()
set(root ${PROJECT_SOURCE_DIR})
file(GLOB storage_sources CONFIGURE_DEPENDS ${root}/common/storage/*.cc)
file(GLOB match_sources CONFIGURE_DEPENDS ${root}/sim/*.cc ${root}/sim/protocol/*.cc
     ${root}/common/rcss/*.cc ${root}/common/soccer/*.cc)
mimic_fuzzer(envelope_fuzz SOURCES envelope_fuzz.cc ${root}/proto/codec.cc LIBS mimic_proto)
mimic_fuzzer(match_fuzz SOURCES match_fuzz.cc ${match_sources} LIBS mimic_core)
mimic_fuzzer(storage_fuzz SOURCES storage_fuzz.cc ${storage_sources} ${root}/proto/codec.cc
             LIBS mimic_proto nlohmann_json::nlohmann_json ZLIB::ZLIB)
