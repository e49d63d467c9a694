// Layering probe (tests/layering/CMakeLists.txt): code that links engine/earth
// includes an earth header. This must compile.
#include "engine/earth/earth.hpp"

double layering_probe_allowed() { return strapgrav::earth::kA_m; }
