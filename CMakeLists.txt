cmake_minimum_required(VERSION 3.22)
project(hxdem VERSION 0.1.0 LANGUAGES CXX C)  # C: FindHDF5 probes with the C compiler

# One build for everything: the engine (pure C++), the proto/case library, the
# server and local runner, the client, tests and benchmarks.
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(HXDEM_NATIVE "Tune the engine for this CPU (-march=native)" OFF)
option(HXDEM_BUILD_TESTS "Build the GoogleTest suites" ON)
option(HXDEM_WERROR "Treat warnings as errors" OFF)
# libFuzzer binaries (clang only): instruments everything for coverage and
# ASan/UBSan; see fuzz/CMakeLists.txt and docs/operations.md.
option(HXDEM_FUZZ "Build the libFuzzer targets (needs clang)" OFF)
if(HXDEM_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "HXDEM_FUZZ needs clang: -DCMAKE_CXX_COMPILER=clang++ -DCMAKE_C_COMPILER=clang")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -g -O1)
  add_link_options(-fsanitize=address,undefined)
endif()

set(HXDEM_WARNINGS -Wall -Wextra -Wpedantic -Wshadow -Wnon-virtual-dtor)
if(HXDEM_WERROR)
  list(APPEND HXDEM_WARNINGS -Werror)
endif()

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(OpenMP REQUIRED)
find_package(Threads REQUIRED)

# Dependencies point inward: common <- engine <- runner <- server and tools;
# common <- proto (+ case library) <- runner, server, client.
# python/ (the Python package and its generated stubs) comes before client/,
# which runs it for `hxdem report`.
add_subdirectory(common)
add_subdirectory(engine)
add_subdirectory(proto)
add_subdirectory(python)
add_subdirectory(server)
add_subdirectory(client)
add_subdirectory(bench)
add_subdirectory(fuzz)

if(HXDEM_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  add_subdirectory(tests)
endif()
