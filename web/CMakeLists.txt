# The dashboard served at GET / (DESIGN.md "Dashboard"): the files of web/
# and the npm libraries they use (installed into web/node_modules by
# deploy/install-deps.sh with `npm ci`), embedded into the binary at build
# time by embed_assets.cmake. Nothing is fetched at build or run time.
set(WEB_DIR ${CMAKE_CURRENT_SOURCE_DIR})
set(UPLOT_DIR ${WEB_DIR}/node_modules/uplot/dist)
if(NOT EXISTS ${UPLOT_DIR}/uPlot.esm.js)
  message(FATAL_ERROR "web/node_modules is missing uPlot: run `bash deploy/install-deps.sh` "
                      "(or `npm ci` in web/) once, then configure again")
endif()

# Our own files (flat: served as /static/BUNDLE/NAME) and the libraries' files.
file(GLOB WEB_OWN CONFIGURE_DEPENDS ${WEB_DIR}/src/*.js ${WEB_DIR}/src/*.css)
set(WEB_ASSETS uPlot.esm.js=${UPLOT_DIR}/uPlot.esm.js uPlot.min.css=${UPLOT_DIR}/uPlot.min.css)
set(WEB_INPUTS ${UPLOT_DIR}/uPlot.esm.js ${UPLOT_DIR}/uPlot.min.css ${WEB_DIR}/src/index.html)
foreach(f IN LISTS WEB_OWN)
  get_filename_component(name ${f} NAME)
  list(APPEND WEB_ASSETS ${name}=${f})
  list(APPEND WEB_INPUTS ${f})
endforeach()

set(WEB_CPP ${CMAKE_CURRENT_BINARY_DIR}/web_assets.cpp)
# A list cannot cross the command line whole: "|" separates its entries.
string(REPLACE ";" "|" WEB_ASSETS_ARG "${WEB_ASSETS}")
add_custom_command(
  OUTPUT ${WEB_CPP}
  COMMAND ${CMAKE_COMMAND} -DOUT=${WEB_CPP} "-DASSETS=${WEB_ASSETS_ARG}" -DINDEX=${WEB_DIR}/src/index.html
          -P ${WEB_DIR}/embed_assets.cmake
  DEPENDS ${WEB_INPUTS} ${WEB_DIR}/embed_assets.cmake
  COMMENT "Embedding the dashboard (web/)"
  VERBATIM)

add_library(strapgrav_web STATIC ${WEB_CPP} ${WEB_DIR}/find_asset.cpp)
target_include_directories(strapgrav_web PUBLIC ${CMAKE_SOURCE_DIR})
target_compile_options(strapgrav_web PRIVATE ${STRAPGRAV_WARNINGS})
