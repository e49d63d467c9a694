# Integration tests against a real PostgreSQL that each test executable
# starts itself through the embedded launcher (tests/integration/pg_fixture.hpp).
# Each executable is one CTest test (they share one cluster per executable);
# those that take long carry the label "long".
find_package(Boost 1.81 REQUIRED)
find_package(OpenSSL REQUIRED)

function(strapgrav_integration_test name)
  cmake_parse_arguments(T "" "TIMEOUT;LABELS" "LIBS" ${ARGN})
  if(NOT EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${name}.cpp)
    return()
  endif()
  add_executable(${name} ${name}.cpp)
  target_link_libraries(${name} PRIVATE strapgrav_db GTest::gtest ${T_LIBS})
  target_include_directories(${name} PRIVATE ${CMAKE_SOURCE_DIR})
  target_include_directories(${name} SYSTEM PRIVATE ${Boost_INCLUDE_DIRS})
  target_compile_options(${name} PRIVATE ${STRAPGRAV_WARNINGS})
  target_compile_definitions(${name} PRIVATE STRAPGRAV_EXE="$<TARGET_FILE:strapgrav>"
                             STRAPGRAV_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
                             STRAPGRAV_BINARY_DIR="${CMAKE_BINARY_DIR}")
  add_test(NAME integration.${name} COMMAND ${name})
  if(NOT T_TIMEOUT)
    set(T_TIMEOUT 300)
  endif()
  set_tests_properties(integration.${name} PROPERTIES TIMEOUT ${T_TIMEOUT} RUN_SERIAL FALSE)
  if(T_LABELS)
    set_tests_properties(integration.${name} PROPERTIES LABELS "${T_LABELS}")
  endif()
endfunction()

strapgrav_integration_test(test_db)
strapgrav_integration_test(test_job_queue)

# The service library of server/service/ (HTTP listener, worker pool,
# process runner, service database and log), linked by the tests that run
# the service in-process.
set(SERVICE_LIBS strapgrav_service strapgrav_api Boost::headers OpenSSL::Crypto)

add_executable(sg_test_worker sg_test_worker.cpp)
target_link_libraries(sg_test_worker PRIVATE strapgrav_service strapgrav_db nlohmann_json::nlohmann_json)
target_include_directories(sg_test_worker PRIVATE ${CMAKE_SOURCE_DIR})
target_compile_options(sg_test_worker PRIVATE ${STRAPGRAV_WARNINGS})

strapgrav_integration_test(test_openapi LIBS ${SERVICE_LIBS})
strapgrav_integration_test(test_http LIBS ${SERVICE_LIBS})
strapgrav_integration_test(test_http_uploads LIBS ${SERVICE_LIBS})
strapgrav_integration_test(test_http_hardening LIBS ${SERVICE_LIBS})
strapgrav_integration_test(test_http_contract LIBS ${SERVICE_LIBS})
strapgrav_integration_test(test_workers LIBS ${SERVICE_LIBS})
strapgrav_integration_test(test_db_faults LIBS ${SERVICE_LIBS})
strapgrav_integration_test(test_http_bench LIBS ${SERVICE_LIBS} LABELS long)
strapgrav_integration_test(test_serve_cli LIBS ${SERVICE_LIBS})
if(TARGET test_workers)
  add_dependencies(test_workers sg_test_worker)
  target_compile_definitions(test_workers PRIVATE SG_TEST_WORKER="$<TARGET_FILE:sg_test_worker>")
endif()
# Fault injection (issue 13, defect 6): postmaster and serve SIGKILL'd, an
# external server stopped and started, with `strapgrav serve` and sg_test_worker.
strapgrav_integration_test(test_pg_restart LIBS ${SERVICE_LIBS} LABELS long TIMEOUT 600)
if(TARGET test_pg_restart)
  add_dependencies(test_pg_restart strapgrav sg_test_worker)
  target_compile_definitions(test_pg_restart PRIVATE SG_TEST_WORKER="$<TARGET_FILE:sg_test_worker>")
endif()
# Fault injection by network cut (a worker and serve in a network namespace,
# the link taken down) and by terminated backends (issue 13, "Prove it").
strapgrav_integration_test(test_net_faults LIBS ${SERVICE_LIBS} LABELS long TIMEOUT 300)
if(TARGET test_net_faults)
  add_dependencies(test_net_faults strapgrav sg_test_worker)
  target_compile_definitions(test_net_faults PRIVATE SG_TEST_WORKER="$<TARGET_FILE:sg_test_worker>")
endif()
if(TARGET test_serve_cli)
  add_dependencies(test_serve_cli strapgrav)
endif()
strapgrav_integration_test(test_end_to_end LIBS ${SERVICE_LIBS} LABELS long TIMEOUT 900)
if(TARGET test_end_to_end)
  add_dependencies(test_end_to_end strapgrav)
endif()

# The campaign routes (crossovers, products) on two flights processed by
# `strapgrav process` through the worker pool.
strapgrav_integration_test(test_campaign_products LIBS ${SERVICE_LIBS})
if(TARGET test_campaign_products)
  add_dependencies(test_campaign_products strapgrav)
endif()

# `strapgrav demo --quick` end to end (the README's first command, bounded).
strapgrav_integration_test(test_demo LIBS ${SERVICE_LIBS} TIMEOUT 600)
if(TARGET test_demo)
  add_dependencies(test_demo strapgrav)
endif()

# The dashboard's files from the route table (no database, no browser), and
# the dashboard in headless Chromium on `strapgrav demo --quick`'s campaign
# (skipped without /usr/bin/chromium).
strapgrav_integration_test(test_dashboard_files LIBS ${SERVICE_LIBS})
strapgrav_integration_test(test_dashboard LIBS ${SERVICE_LIBS} TIMEOUT 300)
if(TARGET test_dashboard)
  add_dependencies(test_dashboard strapgrav)
endif()

# Soak (issue 13): `strapgrav serve` under concurrent uploads, jobs and
# pollers for STRAPGRAV_SOAK_S seconds (45; STRAPGRAV_LONG=1: 600); RSS,
# descriptors and database backends must not grow after the warm-up.
strapgrav_integration_test(test_soak LIBS ${SERVICE_LIBS} LABELS long TIMEOUT 900)
if(TARGET test_soak)
  add_dependencies(test_soak strapgrav)
endif()
