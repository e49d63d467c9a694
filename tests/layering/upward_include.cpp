// Layering probe (tests/layering/CMakeLists.txt): code that links only
// engine/earth includes a simulation header. This must not compile.
#include "engine/simulation/simulator.hpp"

int layering_probe_upward() { return 0; }
