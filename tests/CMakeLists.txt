find_package(GTest REQUIRED)
find_package(benchmark REQUIRED)
include(GoogleTest)

# Unit tests: one executable per tests/unit/<subsystem>/test_<concept>.cpp
# (the folders mirror engine/), each discovered test by test (so a file under
# work never blocks the others).
file(GLOB_RECURSE UNIT_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/unit/test_*.cpp)
# Unit test files whose tests are long: CTest label "long" (deploy/test.sh
# runs them in their bounded form unless STRAPGRAV_LONG=1; `ctest -LE long`
# leaves them out).
set(LONG_UNIT_TESTS test_campaign_acceptance test_thermal_acceptance test_thermal_error_budget test_rtm_acceptance)
foreach(src ${UNIT_SOURCES})
  get_filename_component(name ${src} NAME_WE)
  set(labels "")
  if(name IN_LIST LONG_UNIT_TESTS)
    set(labels LABELS long)
  endif()
  add_executable(${name} ${src})
  target_link_libraries(${name} PRIVATE strapgrav_engine GTest::gtest GTest::gtest_main)
  if(src MATCHES "/unit/db/")  # db/ without a server: SQLSTATE mapping, the supervisor
    target_link_libraries(${name} PRIVATE strapgrav_db)
  endif()
  target_compile_options(${name} PRIVATE ${STRAPGRAV_WARNINGS})
  target_compile_definitions(${name} PRIVATE STRAPGRAV_EXE="$<TARGET_FILE:strapgrav>"
                             STRAPGRAV_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
  # Only the tests that run the command line wait for it (the sanitizer
  # builds build a few tests, not the executable).
  file(READ ${src} text)
  if(text MATCHES "STRAPGRAV_EXE|cli_runner")
    add_dependencies(${name} strapgrav)
  endif()
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 900 ${labels})
endforeach()

# Benchmarks: built always, run by `strapgrav-bench` / deploy/bench.sh, never
# timed inside the unit tests.
file(GLOB BENCH_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/bench/*.cpp)
if(BENCH_SOURCES)
  add_executable(engine_bench ${BENCH_SOURCES})
  target_link_libraries(engine_bench PRIVATE strapgrav_engine benchmark::benchmark)
  target_compile_options(engine_bench PRIVATE ${STRAPGRAV_WARNINGS})
endif()

add_subdirectory(layering)

if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/integration/CMakeLists.txt)
  add_subdirectory(integration)
endif()

# libFuzzer targets, one per reader or parser, with their seed corpora
# (tests/fuzz/corpus/<target>/); clang builds with STRAPGRAV_FUZZ only.
if(STRAPGRAV_FUZZ)
  add_subdirectory(fuzz)
endif()
