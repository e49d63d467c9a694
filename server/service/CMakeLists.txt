# The service: Boost.Beast HTTP listener in front of api::Service, the worker
# pool on the PostgreSQL job queue, the process runner, the service database
# (embedded or external PostgreSQL) and the service log. Boost.Beast/Asio are
# header-only (SYSTEM via the imported target).
find_package(Boost 1.81 REQUIRED)
file(GLOB_RECURSE SERVICE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(strapgrav_service STATIC ${SERVICE_SOURCES})
target_include_directories(strapgrav_service PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(strapgrav_service PUBLIC strapgrav_api strapgrav_db Boost::headers Threads::Threads
                      PRIVATE strapgrav_engine_earth nlohmann_json::nlohmann_json)
target_compile_options(strapgrav_service PRIVATE ${STRAPGRAV_WARNINGS})
