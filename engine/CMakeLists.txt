# The numerical core: a plain library with no I/O policy and no server headers.
file(GLOB ENGINE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(strapgrav_engine STATIC ${ENGINE_SOURCES})
target_include_directories(strapgrav_engine PUBLIC ${CMAKE_SOURCE_DIR})
target_include_directories(strapgrav_engine SYSTEM PUBLIC ${GeographicLib_INCLUDE_DIRS})
target_link_libraries(strapgrav_engine PUBLIC Eigen3::Eigen ${GeographicLib_LIBRARIES}
                      nlohmann_json::nlohmann_json)
target_compile_options(strapgrav_engine PRIVATE ${STRAPGRAV_WARNINGS})
