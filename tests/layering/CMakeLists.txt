# The engine's layering is enforced by the build (engine/CMakeLists.txt): a
# subsystem sees only the headers of the subsystems it links. These probes
# check that: each is a target outside `all` that a CTest builds.
#   layering.upward_include_fails: earth/ code including the simulator does
#     not compile: the compiler finds no such header;
#   layering.allowed_include_builds: the same probe including an earth/
#     header builds, so the failure above is the layering, not the probe.
add_library(layering_probe_upward STATIC EXCLUDE_FROM_ALL upward_include.cpp)
target_link_libraries(layering_probe_upward PRIVATE strapgrav_engine_earth)
add_library(layering_probe_allowed STATIC EXCLUDE_FROM_ALL allowed_include.cpp)
target_link_libraries(layering_probe_allowed PRIVATE strapgrav_engine_earth)
add_test(NAME layering.upward_include_fails
         COMMAND ${CMAKE_COMMAND} --build ${CMAKE_BINARY_DIR} --target layering_probe_upward)
# Passes only when the compiler says the header is not there (not for any
# other failure of the build).
set_tests_properties(layering.upward_include_fails PROPERTIES
  PASS_REGULAR_EXPRESSION "engine/simulation/simulator.hpp: No such file or directory")
add_test(NAME layering.allowed_include_builds
         COMMAND ${CMAKE_COMMAND} --build ${CMAKE_BINARY_DIR} --target layering_probe_allowed)
# Both build into the same tree: never at the same time as each other.
set_tests_properties(layering.upward_include_fails layering.allowed_include_builds
                     PROPERTIES RESOURCE_LOCK layering_build)
