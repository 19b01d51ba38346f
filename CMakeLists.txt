cmake_minimum_required(VERSION 3.25)
project(mimic VERSION 0.1.0 LANGUAGES CXX)

# One project; every folder is one library (or one thin executable). See ../README.md.
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(MIMIC_BUILD_TESTS "Build the GoogleTest suites (tests/)" ON)
option(MIMIC_BUILD_BENCHMARKS "Build the benchmarks (bench/)" ON)
option(MIMIC_BUILD_FUZZERS "Build libFuzzer targets (needs clang)" OFF)
option(MIMIC_NATIVE "Compile for this machine's CPU (-march=native); the network's speed depends on it" ON)
option(MIMIC_PORTABLE "Compile for any x86-64 with AVX2 and FMA (-march=x86-64-v3), for packages and images; the GEMM still picks AVX-512 at run time where the CPU has it. Overrides MIMIC_NATIVE" OFF)
set(MIMIC_SANITIZE "" CACHE STRING "Sanitizers to build with, e.g. address,undefined or thread")

add_compile_options(-Wall -Wextra -Wpedantic -Wshadow -Wnon-virtual-dtor)
# Position-independent code everywhere, so the libraries also link into the Python module
# (python/); -fno-semantic-interposition keeps GCC inlining within a file as without -fPIC.
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
add_compile_options(-fno-semantic-interposition)
if(MIMIC_PORTABLE)
  add_compile_options(-march=x86-64-v3 -mtune=generic)
elseif(MIMIC_NATIVE)
  add_compile_options(-march=native)
endif()
# No silent fused multiply-add: simulator trajectories must not depend on compiler contraction choices.
add_compile_options(-ffp-contract=off)
if(MIMIC_SANITIZE)
  add_compile_options(-fsanitize=${MIMIC_SANITIZE} -fno-omit-frame-pointer)
  add_link_options(-fsanitize=${MIMIC_SANITIZE})
endif()

find_package(Threads REQUIRED)
find_package(cppzmq REQUIRED)          # also finds ZeroMQ (libzmq)
find_package(Protobuf REQUIRED)
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(fmt REQUIRED)
find_package(spdlog REQUIRED)
find_package(CLI11 REQUIRED)
find_package(nlohmann_json REQUIRED)
find_package(ZLIB REQUIRED)
if(MIMIC_BUILD_TESTS)
  find_package(GTest REQUIRED)
  enable_testing()
endif()
if(MIMIC_BUILD_BENCHMARKS)
  find_package(benchmark REQUIRED)
endif()

# Libraries include each other as "common/core/geometry.h", "sim/world.h", ...
include_directories(${PROJECT_SOURCE_DIR} ${PROJECT_BINARY_DIR})

# The version a binary's --version prints (common/core/command_line.h; mimic-server's own parser).
function(mimic_executable_version target)
  target_compile_definitions(${target} PRIVATE MIMIC_VERSION="${PROJECT_VERSION}")
endfunction()

# Libraries first (dependency order), then executables. MIMIC_SKIP_DIRS (a ;-list) leaves folders
# out, e.g. one that is being rewritten.
set(MIMIC_SKIP_DIRS "" CACHE STRING "Folders not to build")
foreach(dir common/core common/metrics proto common/soccer common/rcss common/storage common/transport
            common/world sim sim/protocol common/features common/net common/improve common/policies common/env
            common/rollout
            sim/server actor learner evaluator common/transport/keygen python hfo tools/improve)
  if(EXISTS ${PROJECT_SOURCE_DIR}/${dir}/CMakeLists.txt AND NOT dir IN_LIST MIMIC_SKIP_DIRS)
    add_subdirectory(${dir})
  endif()
endforeach()

if(MIMIC_BUILD_TESTS)
  add_subdirectory(tests)
endif()
if(MIMIC_BUILD_BENCHMARKS)
  add_subdirectory(bench)
endif()
include(cmake/Install.cmake)
