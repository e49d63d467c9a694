cmake_minimum_required(VERSION 3.25)
project(strapgrav VERSION 0.1.0 LANGUAGES CXX)

# Release by default: the benchmarks and the long simulations assume it.
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})

list(APPEND CMAKE_MODULE_PATH /usr/share/cmake/geographiclib)

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(GeographicLib REQUIRED)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(Threads REQUIRED)

# Warnings are errors for project code only (not for third-party headers,
# which are included as SYSTEM).
set(STRAPGRAV_WARNINGS -Wall -Wextra -Wpedantic -Wshadow -Wconversion
    -Wno-sign-conversion -Werror)

option(STRAPGRAV_NATIVE "Optimise for the build machine's CPU" OFF)
if(STRAPGRAV_NATIVE)
  add_compile_options(-march=native)
endif()

# Sanitizer and fuzzing builds (deploy/test-sanitizers.sh, clang):
# STRAPGRAV_SANITIZE is the -fsanitize= list ("address,undefined" or
# "thread") applied to every target; STRAPGRAV_FUZZ adds libFuzzer's
# coverage instrumentation to the libraries and builds the fuzz targets of
# tests/fuzz (which link -fsanitize=fuzzer). A sanitizer report aborts the
# run (no recovery), so that a test or a fuzzer fails on it.
set(STRAPGRAV_SANITIZE "" CACHE STRING "-fsanitize= list for every target (empty: none)")
option(STRAPGRAV_FUZZ "Build the libFuzzer targets of tests/fuzz (clang only)" OFF)
if(STRAPGRAV_SANITIZE)
  add_compile_options(-fsanitize=${STRAPGRAV_SANITIZE} -fno-sanitize-recover=all -fno-omit-frame-pointer)
  add_link_options(-fsanitize=${STRAPGRAV_SANITIZE})
endif()
if(STRAPGRAV_FUZZ)
  add_compile_options(-fsanitize=fuzzer-no-link)
endif()

add_subdirectory(engine)
if(EXISTS ${CMAKE_SOURCE_DIR}/db/CMakeLists.txt)
  add_subdirectory(db)
endif()
add_subdirectory(web)
if(EXISTS ${CMAKE_SOURCE_DIR}/api/CMakeLists.txt)
  add_subdirectory(api)
endif()
add_subdirectory(server)

include(CTest)
if(BUILD_TESTING)
  add_subdirectory(tests)
endif()
