find_package(GTest REQUIRED)
find_package(benchmark REQUIRED)
include(GoogleTest)

# Unit tests of the engine: one executable, discovered test by test.
file(GLOB UNIT_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/unit/*.cpp)
add_executable(engine_tests ${UNIT_SOURCES})
target_link_libraries(engine_tests PRIVATE strapgrav_engine GTest::gtest GTest::gtest_main)
target_compile_options(engine_tests PRIVATE ${STRAPGRAV_WARNINGS})
target_compile_definitions(engine_tests PRIVATE
  STRAPGRAV_EXE="$<TARGET_FILE:strapgrav>")
add_dependencies(engine_tests strapgrav)
gtest_discover_tests(engine_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 900)

# Benchmarks: built always, run by `strapgrav-bench` / deploy/bench.sh, never
# timed inside the unit tests.
file(GLOB BENCH_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/bench/*.cpp)
if(BENCH_SOURCES)
  add_executable(engine_bench ${BENCH_SOURCES})
  target_link_libraries(engine_bench PRIVATE strapgrav_engine benchmark::benchmark)
  target_compile_options(engine_bench PRIVATE ${STRAPGRAV_WARNINGS})
endif()

if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/integration/CMakeLists.txt)
  add_subdirectory(integration)
endif()
