// The strapgrav command line as a whole (server/cli/main.cpp).
#include <gtest/gtest.h>

#include <algorithm>
#include <regex>
#include <string>
#include <vector>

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

namespace {

/// The subcommands `strapgrav --help` lists, with the nested ones of
/// `token` and `study`.
std::vector<std::string> subcommands() {
  int status = -1;
  const std::string help = run_cli("--help", &status);
  std::vector<std::string> out;
  const std::regex line("\n  ([a-z][a-z-]*)  ");
  for (auto it = std::sregex_iterator(help.begin(), help.end(), line); it != std::sregex_iterator(); ++it)
    out.push_back((*it)[1]);
  for (const std::string& parent : {std::string("token"), std::string("study")}) {
    const std::string sub = run_cli(parent + " --help", &status);
    for (auto it = std::sregex_iterator(sub.begin(), sub.end(), line); it != std::sregex_iterator(); ++it)
      out.push_back(parent + " " + std::string((*it)[1]));
  }
  return out;
}

}  // namespace

// One dialect (issue 12): every numeric option carries its unit in its name
// (--lat-deg, --timeout-s), unless it is a count or a pure number, and shows
// its default in --help. A new option without either fails here.
TEST(CommandLine, EveryNumericOptionNamesItsUnitAndShowsItsDefault) {
  const std::vector<std::string> subs = subcommands();
  ASSERT_GE(subs.size(), 16u);
  const std::regex unit_suffix(".*-(s|hz|deg|m|km|mps|mps2|rad|radps|arcsec|arcmin|mgal|mgal-per-h|c|g|mb|kg-m3)$");
  const std::vector<std::string> unitless{"--workers", "--max-connections", "--http-threads", "--degree",
                                          "--zbias-degree", "--threshold", "--flights", "--reject-k"};
  // "--name TYPE[:CHECK[ in [a - b]]][=DEFAULT| REQUIRED]", CLI11's help line.
  const std::regex numeric("\n  (--[a-z0-9-]+) (FLOAT|INT|UINT)(:[A-Z]+(?: in \\[[^\\]]*\\])?)?(=[^ \n]+| REQUIRED)?");
  int checked = 0;
  for (const std::string& sub : subs) {
    int status = -1;
    const std::string help = run_cli(sub + " --help", &status);
    EXPECT_EQ(status, 0) << sub;
    for (auto it = std::sregex_iterator(help.begin(), help.end(), numeric); it != std::sregex_iterator(); ++it) {
      const std::string name = (*it)[1], shown = (*it)[4];
      ++checked;
      if (std::find(unitless.begin(), unitless.end(), name) == unitless.end()) {
        EXPECT_TRUE(std::regex_match(name, unit_suffix)) << sub << " " << name << ": no unit in the name";
      }
      EXPECT_FALSE(shown.empty()) << sub << " " << name << ": no default shown";
    }
  }
  EXPECT_GT(checked, 40);
}

// The former names (before the units) still work, hidden from --help.
TEST(CommandLine, FormerOptionNamesAreAcceptedButNotShown) {
  int status = -1;
  const std::string help = run_cli("observability --help", &status);
  EXPECT_NE(help.find("--lat-deg"), std::string::npos);
  EXPECT_EQ(help.find("--lat "), std::string::npos) << help;
  const std::string a = run_cli("observability --psi NE --dg D --lat 30", &status);
  EXPECT_EQ(status, 0) << a;
  const std::string b = run_cli("observability --psi NE --dg D --lat-deg 30", &status);
  EXPECT_EQ(status, 0) << b;
  EXPECT_EQ(a, b);
  const std::string c = run_cli("observability --psi NE --dg D --lat-deg 60", &status);
  EXPECT_NE(a, c) << "the latitude changed nothing: the option is not read";
}

// process --example-config prints the commented config; the engine test
// (test_processing_config) checks that it is complete and parses to the defaults.
TEST(CommandLine, ProcessPrintsAnExampleConfig) {
  int status = -1;
  const std::string out = run_cli("process --example-config", &status);
  EXPECT_EQ(status, 0) << out;
  EXPECT_NE(out.find("\"lever_arm_m\""), std::string::npos) << out;
  EXPECT_NE(out.find("\"filter\""), std::string::npos) << out;
  const std::string missing = run_cli("process --imu x.csv", &status);
  EXPECT_NE(status, 0);
  EXPECT_NE(missing.find("--gnss is required"), std::string::npos) << missing;
}
