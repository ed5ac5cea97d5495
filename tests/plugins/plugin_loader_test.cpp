// SPDX-License-Identifier: MIT
// Unit under test: the plug-in loader (open_plugin, PluginRegistry, instantiate, call_plugin).
#include <curio/engine/host/plugin_loader.hpp>

#include <filesystem>
#include <fstream>

#include <unistd.h>

#include <gtest/gtest.h>

namespace curio {
namespace {
namespace fs = std::filesystem;

std::string load_error(const std::string& path) {
  try {
    open_plugin(path);
  } catch (const PluginLoadError& e) {
    EXPECT_EQ(e.path(), path);
    return e.what();
  }
  return "no error";
}

TEST(PluginLoaderTest, OpensAWellFormedPlugin) {
  const LoadedPlugin p = open_plugin(FIXTURE_GOOD_POLICY);
  EXPECT_EQ(p.name, "fixture_good");
  EXPECT_EQ(p.kind, PluginKind::policy);
  EXPECT_EQ(p.version, "0.1.0");
  EXPECT_EQ(p.abi_version, CURIO_PLUGIN_ABI_VERSION);
  EXPECT_EQ(p.sdk_version, CURIO_VERSION_STRING);
  auto policy = instantiate<Policy>(p);
  ASSERT_NE(policy, nullptr);
  ASSERT_EQ(policy->param_specs().size(), 1u);
  EXPECT_EQ(policy->param_specs()[0].name, "level");
}

TEST(PluginLoaderTest, MissingFile) {
  EXPECT_EQ(load_error("/nonexistent/libcurio_policy_x.so"),
            "cannot load '/nonexistent/libcurio_policy_x.so': no such file");
}

TEST(PluginLoaderTest, NotASharedObject) {
  // Longer than an ELF header, so that dlopen reads it and rejects the magic number.
  const fs::path file =
      fs::temp_directory_path() / ("libcurio_policy_garbage_" + std::to_string(::getpid()) + ".so");
  std::ofstream(file) << std::string(200, 'x') << "\n";
  const std::string msg = load_error(file.string());
  EXPECT_EQ(msg.rfind("cannot load '" + file.string() + "': ", 0), 0u) << msg;
  EXPECT_NE(msg.find("invalid ELF header"), std::string::npos) << msg;
  fs::remove(file);
}

TEST(PluginLoaderTest, NoEntrySymbol) {
  const std::string path = FIXTURE_NO_ENTRY_SYMBOL;
  EXPECT_EQ(load_error(path), "'" + path +
                                  "' is not a curio plug-in: it exports no 'curio_plugin_entry' "
                                  "(missing CURIO_REGISTER_* line, or symbols hidden?)");
}

TEST(PluginLoaderTest, AbiMismatch) {
  const std::string path = FIXTURE_BAD_ABI_VERSION;
  EXPECT_EQ(load_error(path),
            "cannot load '" + path + "': built for plug-in ABI 999, this curio speaks ABI " +
                std::to_string(CURIO_PLUGIN_ABI_VERSION) + "; rebuild it with find_package(curio " +
                std::to_string(CURIO_VERSION_MAJOR) + ")");
}

TEST(PluginLoaderTest, InfoSizeMismatch) {
  const std::string path = FIXTURE_BAD_INFO_SIZE;
  EXPECT_EQ(load_error(path), "cannot load '" + path +
                                  "': its PluginInfo is 40 bytes, this curio expects " +
                                  std::to_string(sizeof(PluginInfo)) +
                                  "; rebuild it against this curio's SDK headers");
}

TEST(PluginLoaderTest, EmptyName) {
  const std::string path = FIXTURE_EMPTY_NAME;
  EXPECT_EQ(load_error(path), "cannot load '" + path + "': the plug-in has an empty name");
}

// Issue 30: a plug-in's name is written into results folders, manifests and report.html;
// a separator or markup in it is refused where it is loaded.
TEST(PluginLoaderTest, NameWithASeparatorOrMarkup) {
  const std::string path = FIXTURE_MARKUP_NAME;
  EXPECT_EQ(load_error(path),
            "cannot load '" + path +
                "': the plug-in's name '../<b>x</b>' has "
                "'/', which a name cannot have (letters, digits, '_', '-' and '.' "
                "only, at most 64)");
}

TEST(PluginLoaderTest, WrongKind) {
  const LoadedPlugin p = open_plugin(FIXTURE_WRONG_KIND);
  try {
    instantiate<Policy>(p);
    FAIL() << "expected a PluginLoadError";
  } catch (const PluginLoadError& e) {
    EXPECT_EQ(std::string(e.what()),
              "'" + p.path +
                  "' is a oracle plug-in ('fixture_oracle'), but this slot needs a policy plug-in");
  }
  EXPECT_NE(instantiate<Oracle>(p), nullptr);
}

TEST(PluginLoaderTest, ExceptionInConstructorNamesThePlugin) {
  const LoadedPlugin p = open_plugin(FIXTURE_THROWS_IN_CONSTRUCTOR);
  try {
    instantiate<Policy>(p);
    FAIL() << "expected a PluginError";
  } catch (const PluginError& e) {
    EXPECT_EQ(std::string(e.what()),
              "plug-in 'fixture_throws_ctor': constructor threw: out of licences");
    EXPECT_EQ(e.plugin(), "fixture_throws_ctor");
  }
}

TEST(PluginLoaderTest, ExceptionInConfigureNamesThePlugin) {
  const LoadedPlugin p = open_plugin(FIXTURE_THROWS_IN_CONFIGURE);
  auto policy = instantiate<Policy>(p);
  PluginConfig config;
  try {
    call_plugin(p.name, "configure", [&] { policy->configure(config); });
    FAIL() << "expected a PluginError";
  } catch (const PluginError& e) {
    EXPECT_EQ(std::string(e.what()),
              "plug-in 'fixture_throws_configure': configure threw: cannot open weights file "
              "'w.bin'");
  }
}

TEST(PluginLoaderTest, ExceptionInChooseNamesThePlugin) {
  const LoadedPlugin p = open_plugin(FIXTURE_THROWS_IN_CHOOSE);
  auto policy = instantiate<Policy>(p);
  RoundState state;
  Rng rng(1);
  try {
    call_plugin(p.name, "choose", [&] { return policy->choose(state, rng); });
    FAIL() << "expected a PluginError";
  } catch (const PluginError& e) {
    EXPECT_EQ(std::string(e.what()),
              "plug-in 'fixture_throws_choose': choose threw: no objects to choose from");
  }
}

TEST(PluginLoaderTest, InstanceKeepsLibraryLoaded) {
  PluginPtr<Policy> policy;
  {
    const LoadedPlugin p = open_plugin(FIXTURE_GOOD_POLICY);
    policy = instantiate<Policy>(p);
  }  // the LoadedPlugin is gone; the instance's deleter still holds the library
  RoundState state;
  Rng rng(1);
  EXPECT_EQ(policy->choose(state, rng).target, 0);
  EXPECT_EQ(policy->traits().trainable, false);
}

TEST(PluginRegistryTest, ScansOnlyCurioFilesAndRecordsRejections) {
  const PluginRegistry registry({FIXTURE_DIR});
  // good_policy, wrong_kind and the throwing ones load; the broken ones are refused.
  EXPECT_EQ(registry.names(PluginKind::policy),
            (std::vector<std::string>{"fixture_good", "fixture_throws_choose",
                                      "fixture_throws_configure", "fixture_throws_ctor"}));
  EXPECT_EQ(registry.names(PluginKind::oracle), std::vector<std::string>{"fixture_oracle"});
  std::vector<std::string> rejected;
  for (const auto& r : registry.rejected()) rejected.push_back(fs::path(r.path).filename());
  std::sort(rejected.begin(), rejected.end());
  EXPECT_EQ(rejected,
            (std::vector<std::string>{
                "libcurio_fixture_bad_abi_version.so", "libcurio_fixture_bad_info_size.so",
                "libcurio_fixture_empty_name.so", "libcurio_fixture_markup_name.so",
                "libcurio_fixture_no_entry_symbol.so", "libcurio_fixture_undefined_symbol.so"}));
}

TEST(PluginRegistryTest, UnknownNameListsAvailableAndSuggests) {
  const PluginRegistry registry({FIXTURE_DIR});
  try {
    registry.find(PluginKind::policy, "fixture_godo");
    FAIL() << "expected a PluginLoadError";
  } catch (const PluginLoadError& e) {
    EXPECT_EQ(std::string(e.what()),
              "no policy named 'fixture_godo'; available: fixture_good, fixture_throws_choose, "
              "fixture_throws_configure, fixture_throws_ctor (did you mean 'fixture_good'?); "
              "searched: " FIXTURE_DIR
              ". For a plug-in of your own, give its file with 'path:' "
              "instead of 'type:', or add its folder to CURIO_PLUGIN_PATH");
  }
}

TEST(PluginRegistryTest, UnknownNameWithoutCloseMatch) {
  const PluginRegistry registry({FIXTURE_DIR});
  try {
    registry.find(PluginKind::visual_system, "clevr_features");
    FAIL() << "expected a PluginLoadError";
  } catch (const PluginLoadError& e) {
    EXPECT_EQ(std::string(e.what()),
              "no vision named 'clevr_features'; available: none; searched: " FIXTURE_DIR
              ". For a plug-in of your own, give its file with 'path:' instead of 'type:', or "
              "add its folder to CURIO_PLUGIN_PATH");
  }
}

TEST(PluginRegistryTest, ResolvesAnExplicitPathAsGiven) {
  const PluginRegistry registry({});
  const fs::path full(FIXTURE_GOOD_POLICY);
  const LoadedPlugin p = resolve_plugin(registry, PluginKind::policy, "", full.string());
  EXPECT_EQ(p.name, "fixture_good");
  // A bare file name is relative to the working directory, never to some other folder.
  EXPECT_THROW(resolve_plugin(registry, PluginKind::policy, "", full.filename().string()),
               PluginLoadError);
  EXPECT_THROW(resolve_plugin(registry, PluginKind::oracle, "", full.string()), PluginLoadError);
}

TEST(PluginRegistryTest, ShippedPluginsAreFoundInTheBuildTree) {
  const PluginRegistry registry({CURIO_TEST_PLUGIN_DIR});
  const auto policies = registry.names(PluginKind::policy);
  EXPECT_NE(std::find(policies.begin(), policies.end(), "random"), policies.end());
  EXPECT_NO_THROW(registry.find(PluginKind::oracle, "clevr"));
  EXPECT_TRUE(registry.rejected().empty());
}

}  // namespace
}  // namespace curio

namespace curio {
namespace {

TEST(PluginLoaderTest, AnUndefinedSymbolIsDemangledWithAHint) {
  try {
    open_plugin(FIXTURE_UNDEFINED_SYMBOL);
    FAIL() << "expected a PluginLoadError";
  } catch (const PluginLoadError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("undefined symbol: curio::nn::missing_layer_size(int) "
                        "[_ZN5curio2nn18missing_layer_sizeEi]"),
              std::string::npos)
        << what;
    EXPECT_NE(what.find("LINK curio::nn"), std::string::npos) << what;
  }
}

}  // namespace
}  // namespace curio
