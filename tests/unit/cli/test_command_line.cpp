// The strapgrav command line as a whole (server/cli/main.cpp).
#include <gtest/gtest.h>

#include <regex>

#include "tests/unit/cli_runner.hpp"

using strapgrav::test::run_cli;

TEST(CommandLine, VersionIsPrintedAndExitsZero) {
  int status = -1;
  const std::string out = run_cli("--version", &status);
  EXPECT_EQ(status, 0) << out;
  EXPECT_TRUE(std::regex_match(out, std::regex("strapgrav [0-9]+\\.[0-9]+\\.[0-9]+\n"))) << out;
}

TEST(CommandLine, NoSubcommandIsRefused) {
  int status = 0;
  const std::string out = run_cli("", &status);
  EXPECT_NE(status, 0);
  EXPECT_NE(out.find("A subcommand is required"), std::string::npos) << out;
}
