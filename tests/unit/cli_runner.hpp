// Runs the strapgrav executable of the build (STRAPGRAV_EXE) from a unit test.
#pragma once

#include <cstdio>
#include <memory>
#include <string>

namespace strapgrav::test {

/// Output (stdout and stderr) of `strapgrav ARGS`; *status gets pclose's status.
inline std::string run_cli(const std::string& args, int* status) {
  const std::string cmd = std::string(STRAPGRAV_EXE) + " " + args + " 2>&1";
  std::unique_ptr<FILE, int (*)(FILE*)> pipe(popen(cmd.c_str(), "r"), pclose);
  std::string out;
  char buf[4096];
  std::size_t got = 0;
  while ((got = std::fread(buf, 1, sizeof buf, pipe.get())) > 0) out.append(buf, got);
  *status = pclose(pipe.release());
  return out;
}

}  // namespace strapgrav::test
