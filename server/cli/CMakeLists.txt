# The strapgrav executable: the command line (main.cpp dispatches, each
# subcommand lives in its own cmd_*.cpp and registers in commands.cpp).
file(GLOB CLI_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_executable(strapgrav ${CLI_SOURCES})
target_link_libraries(strapgrav PRIVATE strapgrav_service strapgrav_engine CLI11::CLI11 Threads::Threads)
target_compile_options(strapgrav PRIVATE ${STRAPGRAV_WARNINGS})
# `strapgrav --version`: the project version of the top CMakeLists.txt.
target_compile_definitions(strapgrav PRIVATE STRAPGRAV_VERSION="${PROJECT_VERSION}")
