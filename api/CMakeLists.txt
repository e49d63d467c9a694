# HTTP API without transport: routes, validation, JSON mapping, uploads.
find_package(OpenSSL REQUIRED)
file(GLOB_RECURSE API_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(strapgrav_api STATIC ${API_SOURCES})
target_include_directories(strapgrav_api PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(strapgrav_api PUBLIC strapgrav_db strapgrav_engine strapgrav_web nlohmann_json::nlohmann_json
                      PRIVATE OpenSSL::Crypto)
target_compile_options(strapgrav_api PRIVATE ${STRAPGRAV_WARNINGS})
