# libFuzzer targets (clang, STRAPGRAV_FUZZ=ON): one executable per
# tests/fuzz/fuzz_<target>.cpp, each defining LLVMFuzzerTestOneInput; its
# seed corpus is tests/fuzz/corpus/<target>/. deploy/test-sanitizers.sh runs
# each for a bounded time.
file(GLOB FUZZ_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/fuzz_*.cpp)
foreach(src ${FUZZ_SOURCES})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_link_libraries(${name} PRIVATE strapgrav_engine)
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_compile_options(${name} PRIVATE ${STRAPGRAV_WARNINGS})
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
endforeach()
# The service's targets: the router and the HTTP request as the session reads it.
foreach(name fuzz_router fuzz_http_request)
  if(TARGET ${name})
    target_link_libraries(${name} PRIVATE strapgrav_service strapgrav_api)
    target_include_directories(${name} PRIVATE ${CMAKE_SOURCE_DIR})
  endif()
endforeach()
# The writer of the seed corpora (make_seed_corpus.sh; not run by CI).
add_executable(write_seed_corpus EXCLUDE_FROM_ALL write_seed_corpus.cpp)
target_link_libraries(write_seed_corpus PRIVATE strapgrav_engine)
target_compile_options(write_seed_corpus PRIVATE ${STRAPGRAV_WARNINGS})
# Boost 1.81's chunked-body parser asserts `n >= 5` when a final chunk's
# trailer arrives a byte at a time: the assert is wrong (the code after it
# asks for more bytes correctly; boostorg/beast PR #2861, fixed upstream in
# 2024). The service is built with NDEBUG, where it is off; so is it here.
if(TARGET fuzz_http_request)
  target_compile_definitions(fuzz_http_request PRIVATE BOOST_DISABLE_ASSERTS)
endif()
