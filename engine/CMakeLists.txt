# The numerical core: a plain library with no I/O policy and no server headers.
#
# One folder per subsystem, each its own static library. A subsystem's
# headers are reachable only through a staged include directory
# (build/engine-include/<name>/engine/<name> -> engine/<name>) that a target
# sees when it links that subsystem, so an include of a subsystem that is not
# among a target's dependencies fails to compile. Dependencies must be
# subsystems declared earlier in this file, so the graph cannot have a cycle.
# engine/README.md draws the map.

set_property(GLOBAL PROPERTY STRAPGRAV_ENGINE_SUBSYSTEMS "")

# The thread-sanitizer build of the service (deploy/test-sanitizers.sh)
# links the engine libraries of another build tree (build/, same compiler
# and flags) instead of compiling the engine again: the engine starts no
# thread and shares no state between calls, so the races TSan looks for are
# in db/, api/ and server/, which that build instruments.
set(STRAPGRAV_ENGINE_PREBUILT "" CACHE PATH
    "build tree whose engine libraries are linked instead of building them (empty: build them)")

# strapgrav_engine_subsystem(NAME [DEPENDS sub...] [LIBS target...])
function(strapgrav_engine_subsystem name)
  cmake_parse_arguments(S "" "" "DEPENDS;LIBS" ${ARGN})
  get_property(declared GLOBAL PROPERTY STRAPGRAV_ENGINE_SUBSYSTEMS)
  foreach(dep ${S_DEPENDS})
    if(NOT dep IN_LIST declared)
      message(FATAL_ERROR "engine/${name} depends on '${dep}', which is not declared "
                          "before it: subsystems may only use those below them")
    endif()
  endforeach()
  set(stage ${CMAKE_BINARY_DIR}/engine-include/${name})
  file(MAKE_DIRECTORY ${stage}/engine)
  file(CREATE_LINK ${CMAKE_CURRENT_SOURCE_DIR}/${name} ${stage}/engine/${name} SYMBOLIC)
  file(GLOB_RECURSE sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${name}/*.cpp)
  set(target strapgrav_engine_${name})
  if(sources AND STRAPGRAV_ENGINE_PREBUILT)
    set(lib ${STRAPGRAV_ENGINE_PREBUILT}/engine/lib${target}.a)
    if(NOT EXISTS ${lib})
      message(FATAL_ERROR "STRAPGRAV_ENGINE_PREBUILT: ${lib} is not built")
    endif()
    add_library(${target} STATIC IMPORTED GLOBAL)
    set_target_properties(${target} PROPERTIES IMPORTED_LOCATION ${lib})
    set(scope INTERFACE)
  elseif(sources)
    add_library(${target} STATIC ${sources})
    set(scope PUBLIC)
    target_compile_options(${target} PRIVATE ${STRAPGRAV_WARNINGS})
  else()
    add_library(${target} INTERFACE)
    set(scope INTERFACE)
  endif()
  target_include_directories(${target} ${scope} ${stage})
  list(TRANSFORM S_DEPENDS PREPEND strapgrav_engine_ OUTPUT_VARIABLE dep_targets)
  target_link_libraries(${target} ${scope} ${dep_targets} ${S_LIBS})
  set_property(GLOBAL APPEND PROPERTY STRAPGRAV_ENGINE_SUBSYSTEMS ${name})
endfunction()

add_library(strapgrav_geographiclib INTERFACE)
target_include_directories(strapgrav_geographiclib SYSTEM INTERFACE ${GeographicLib_INCLUDE_DIRS})
target_link_libraries(strapgrav_geographiclib INTERFACE ${GeographicLib_LIBRARIES})

# GeoTIFF DEMs (formats/dem_file): libtiff and libgeotiff from Debian
# (libgeotiff-dev ships no CMake package). GDAL, the reader the issue named,
# cannot be installed beside libboost1.81-dev on Debian 12 (libgdal-dev needs
# libkml-dev, which needs libboost1.74-dev).
find_package(TIFF REQUIRED)
find_path(GEOTIFF_INCLUDE_DIR geotiff/geotiff.h REQUIRED)
find_library(GEOTIFF_LIBRARY geotiff REQUIRED)
add_library(strapgrav_geotiff INTERFACE)
target_include_directories(strapgrav_geotiff SYSTEM INTERFACE ${GEOTIFF_INCLUDE_DIR})
target_link_libraries(strapgrav_geotiff INTERFACE ${GEOTIFF_LIBRARY} TIFF::TIFF)

# Bottom to top; the order is the layering.
strapgrav_engine_subsystem(core        LIBS Eigen3::Eigen)
strapgrav_engine_subsystem(math        DEPENDS core)
strapgrav_engine_subsystem(earth       DEPENDS core math LIBS strapgrav_geographiclib)
strapgrav_engine_subsystem(terrain     DEPENDS core math earth)
strapgrav_engine_subsystem(formats     DEPENDS core earth terrain LIBS nlohmann_json::nlohmann_json strapgrav_geotiff)
strapgrav_engine_subsystem(sensors     DEPENDS core earth formats)
strapgrav_engine_subsystem(nav         DEPENDS core math earth)
strapgrav_engine_subsystem(estimation  DEPENDS core math earth nav)
strapgrav_engine_subsystem(calibration DEPENDS core math earth formats sensors)
strapgrav_engine_subsystem(simulation  DEPENDS core math earth terrain formats sensors calibration)
strapgrav_engine_subsystem(processing  DEPENDS core math earth terrain formats sensors nav estimation calibration)
strapgrav_engine_subsystem(campaign    DEPENDS core earth terrain formats calibration processing)
strapgrav_engine_subsystem(analysis    DEPENDS core math earth terrain formats sensors nav estimation
                                               calibration simulation processing)

# The whole engine, for the executable and the tests.
add_library(strapgrav_engine INTERFACE)
get_property(declared GLOBAL PROPERTY STRAPGRAV_ENGINE_SUBSYSTEMS)
list(TRANSFORM declared PREPEND strapgrav_engine_ OUTPUT_VARIABLE all_engine)
target_link_libraries(strapgrav_engine INTERFACE ${all_engine})
target_include_directories(strapgrav_engine INTERFACE ${CMAKE_SOURCE_DIR})
