# PostgreSQL access: libpq RAII layer, pool, migrations, repositories, job
# queue and the embedded-PostgreSQL launcher. Depends on libpq only.
find_package(PostgreSQL REQUIRED)
file(GLOB DB_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(strapgrav_db STATIC ${DB_SOURCES})
target_include_directories(strapgrav_db PUBLIC ${CMAKE_SOURCE_DIR})
target_include_directories(strapgrav_db SYSTEM PRIVATE ${PostgreSQL_INCLUDE_DIRS})
target_link_libraries(strapgrav_db PUBLIC PostgreSQL::PostgreSQL Threads::Threads)
target_compile_options(strapgrav_db PRIVATE ${STRAPGRAV_WARNINGS})
