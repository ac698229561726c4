cmake_minimum_required(VERSION 3.20)
project(ttsim VERSION 0.1.0 LANGUAGES C CXX)

# C++17: Simbody 3.7's headers do not compile as C++20 (deps.md §5.1).
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "" FORCE)
endif()

set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
set(CMAKE_LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)
set(CMAKE_ARCHIVE_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)

# Reproducibility rules (DESIGN.md "Floating point"): no FMA contraction, no fast-math,
# baseline x86-64 ISA. These flags are also written into every run manifest.
set(TTSIM_FP_FLAGS -ffp-contract=off -fno-fast-math)
set(TTSIM_WARN_FLAGS -Wall -Wextra)
add_compile_options(${TTSIM_FP_FLAGS})
if(TTSIM_BUILD_FUZZ)
  # Instrument everything for coverage and sanitizers; the fuzz target links libFuzzer.
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

option(TTSIM_BUILD_TESTS "Build the GoogleTest suite" ON)
option(TTSIM_BUILD_BENCH "Build the Google Benchmark programs" ON)
option(TTSIM_BUILD_FUZZ "Build libFuzzer targets (needs clang)" OFF)

find_package(SUNDIALS 6.4 REQUIRED CONFIG COMPONENTS cvode)
find_package(Eigen3 3.4 REQUIRED CONFIG)
find_package(Simbody 3.7 REQUIRED CONFIG)
find_package(fcl 0.7 REQUIRED CONFIG)
find_package(Protobuf 3.21 REQUIRED)
find_package(OpenSSL 3 REQUIRED)      # SHA-256 for digests and the canonical scenario hash
find_package(ZLIB REQUIRED)           # CRC-32 of log records
find_package(CLI11 2.1 REQUIRED CONFIG)
find_package(Threads REQUIRED)
if(TTSIM_BUILD_TESTS)
  find_package(GTest 1.12 REQUIRED CONFIG)
  enable_testing()
  include(GoogleTest)
endif()
if(TTSIM_BUILD_BENCH)
  find_package(benchmark REQUIRED CONFIG)
endif()

# Everything a run manifest records about how this binary was built.
string(JOIN " " TTSIM_FP_FLAGS_STR ${TTSIM_FP_FLAGS})
string(TOUPPER "${CMAKE_BUILD_TYPE}" TTSIM_BUILD_TYPE_UC)
set(TTSIM_BUILD_FLAGS "${CMAKE_CXX_COMPILER_ID} ${CMAKE_CXX_COMPILER_VERSION}; ${CMAKE_BUILD_TYPE}; ${CMAKE_CXX_FLAGS} ${CMAKE_CXX_FLAGS_${TTSIM_BUILD_TYPE_UC}} ${TTSIM_FP_FLAGS_STR}")

include(cmake/ttsim.cmake)

add_subdirectory(engine)
add_subdirectory(models)
add_subdirectory(plugins)
add_subdirectory(hw_bridge)
add_subdirectory(apps)
if(TTSIM_BUILD_TESTS)
  add_subdirectory(tests)
endif()
if(TTSIM_BUILD_FUZZ)
  add_subdirectory(tests/fuzz)
endif()
if(TTSIM_BUILD_BENCH)
  add_subdirectory(bench)
endif()
