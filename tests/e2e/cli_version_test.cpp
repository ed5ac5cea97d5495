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
    const std::string want =
        std::string(tool) + " " + CURIO_VERSION_STRING + " (plug-in ABI " +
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
