// SPDX-License-Identifier: MIT
// Every curio tool answers --version with its name, curio's version and the plug-in ABI,
// and exits 0, and its usage line names the tool (docs: README, Tools).
#include <gtest/gtest.h>

#include <string>

#include <curio/version.hpp>

#include "support/tool_runner.hpp"

namespace {

TEST(CliVersion, EveryToolPrintsItsNameAndVersion) {
  curio::testing::ScratchDir dir("curio_cli_version");
  for (const char* tool : {"curio-run", "curio-train", "curio-report", "curio-ask", "curio-data",
                           "curio-oracle", "curio-vision", "curio-bench"}) {
    const auto r = curio::testing::run_command(
        std::string(CURIO_TEST_BIN_DIR) + "/" + tool + " --version", dir.path());
    EXPECT_EQ(r.exit_code, 0) << tool << ": " << r.all();
    const std::string want = std::string(tool) + " " + CURIO_VERSION_STRING + " (plug-in ABI " +
                             std::to_string(CURIO_PLUGIN_ABI_VERSION);
    EXPECT_EQ(r.out.rfind(want, 0), 0u) << tool << " printed: " << r.all();
    // Usage names the tool, not the path it was started from.
    const auto help = curio::testing::run_command(
        std::string(CURIO_TEST_BIN_DIR) + "/" + tool + " --help", dir.path());
    EXPECT_EQ(help.exit_code, 0) << tool;
    EXPECT_NE(help.out.find("Usage: " + std::string(tool) + " "), std::string::npos)
        << tool << ": " << help.out.substr(0, 400);
  }
}

}  // namespace

namespace {

// Issue 29: an unknown flag is named, with the nearest of the tool's own flags, for
// subcommands too, instead of CLI11's blame of the arguments after it or of a required
// option it hid.
TEST(CliUsage, AnUnknownFlagIsNamedWithTheNearestKnownOne) {
  curio::testing::ScratchDir dir("curio_cli_usage");
  auto run = [&](const std::string& args) {
    return curio::testing::run_command(std::string(CURIO_TEST_BIN_DIR) + "/" + args, dir.path());
  };
  auto r = run("curio-run --treads 2 experiments/quick.yaml");
  EXPECT_EQ(r.exit_code, 2) << r.all();
  EXPECT_NE(r.err.find("curio-run: unknown option '--treads'; did you mean '--threads'? "
                       "(see curio-run --help)"),
            std::string::npos)
      << r.err;
  r = run("curio-data generate --bogus");
  EXPECT_EQ(r.exit_code, 2) << r.all();
  EXPECT_NE(r.err.find("unknown option '--bogus'"), std::string::npos) << r.err;
  EXPECT_EQ(r.err.find("is required"), std::string::npos) << r.err;
  r = run("curio-data generate --splt standard --out x");
  EXPECT_NE(r.err.find("unknown option '--splt'; did you mean '--split'?"), std::string::npos)
      << r.err;
  r = run("curio-train --resum experiments/quick.yaml");
  EXPECT_NE(r.err.find("did you mean '--resume'?"), std::string::npos) << r.err;
  // A flag far from every known one is named without a guess.
  r = run("curio-report --zzzzzzzz results");
  EXPECT_EQ(r.exit_code, 2) << r.all();
  EXPECT_NE(r.err.find("unknown option '--zzzzzzzz' (see curio-report --help)"), std::string::npos)
      << r.err;
  // Negative numbers are values, not flags: the message stays CLI11's own.
  r = run("curio-run --threads -3 experiments/quick.yaml");
  EXPECT_EQ(r.err.find("unknown option"), std::string::npos) << r.err;
}

}  // namespace
