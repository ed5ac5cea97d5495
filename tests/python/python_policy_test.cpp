// SPDX-License-Identifier: MIT
// End to end: the python policy plug-in under the real curio-run. The Python port of the
// Entropy baseline writes the C++ plug-in's fold files byte for byte (with fold threads, and
// under mpirun);
// NumPy imports inside the embedded interpreter; a Python exception fails its fold with the
// traceback while the other fold goes on; bad params are located errors.
#include <sys/stat.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "support/tool_runner.hpp"

namespace {
namespace fs = std::filesystem;
using curio::testing::read_text;
using curio::testing::shell_quote;

class PythonPolicyTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    root_ = fs::temp_directory_path() / ("curio_python_policy_test_" + std::to_string(::getpid()));
    fs::remove_all(root_);
    fs::create_directories(root_);
    ::setenv("CURIO_CACHE_DIR", (root_ / "cache").c_str(), 1);
  }
  static void TearDownTestSuite() { fs::remove_all(root_); }

  static curio::testing::ToolResult run(const std::string& args) {
    return curio::testing::run_command(std::string(CURIO_TEST_BIN_DIR) + "/curio-run " + args,
                                       root_ / "io");
  }
  static std::string policies_dir() {
    return std::string(CURIO_TEST_SOURCE_DIR) + "/tests/python/policies";
  }
  // An experiment of `policies` (YAML list items) on the shared tiny dataset.
  static fs::path experiment(const std::string& name, const std::string& policies) {
    const fs::path p = root_ / (name + ".yaml");
    std::ofstream(p)
        << "schema_version: 1\nexperiment: " << name << "\nseed: 7\n"
        << "datasets:\n  tiny: {path: " << (root_ / "tiny").string()
        << ", generate: {split: standard, subset: test, count: 8, width: 120, "
           "height: 80}}\n"
        << "evaluate: [tiny]\nprotocol: {folds: 2, images_per_fold: 4, rounds: 8, "
           "recall_at: [1, 8]}\nvision: {type: clevr_features}\noracle: {type: clevr}\n"
        << "output_dir: " << (root_ / "out").string() << "\npolicies:\n"
        << policies;
    return p;
  }
  static std::string policy(const std::string& label, const std::string& file,
                            const std::string& cls, const std::string& extra = "") {
    return "  - {label: " + label + ", type: python, params: {file: " + policies_dir() + "/" +
           file + ", class: " + cls + (extra.empty() ? "" : ", " + extra) + "}}\n";
  }
  static fs::path root_;
};
fs::path PythonPolicyTest::root_;

TEST_F(PythonPolicyTest, ThePythonEntropyPortWritesTheCppPluginsBytes) {
  const std::string file =
      std::string(CURIO_TEST_SOURCE_DIR) + "/tests/data/experiments/python_tiny.yaml";
  const auto r = run(shell_quote(file) + " --quiet --threads 2 --set datasets.tiny.path=" +
                     (root_ / "tiny").string() + " --set output_dir=" + (root_ / "out").string());
  ASSERT_EQ(r.exit_code, 0) << r.all();
  const fs::path out = root_ / "out" / "python_tiny";
  for (const auto& [cpp, py] : {std::pair{"entropy", "entropypy"}, {"entropyall", "entropyallpy"}})
    for (const char* name :
         {"fold_00.csv", "fold_01.csv", "fold_00_recognition.csv", "fold_01_recognition.csv"}) {
      const fs::path a = out / cpp / "tiny" / name, b = out / py / "tiny" / name;
      if (!fs::exists(a)) continue;  // recognition files only where the protocol measures it
      const std::string bytes = read_text(a);
      ASSERT_FALSE(bytes.empty()) << a;
      EXPECT_EQ(bytes, read_text(b)) << a << " vs " << b;
    }
  // The two settings ask different questions: the comparison above is not vacuous.
  EXPECT_NE(read_text(out / "entropy" / "tiny" / "fold_00.csv"),
            read_text(out / "entropyall" / "tiny" / "fold_00.csv"));

  // Under mpirun every rank embeds its own interpreter; the bytes stay those of threads.
  const std::string mpiexec = CURIO_TEST_MPIEXEC;
  if (mpiexec.empty() || run("--version").out.find("MPI") == std::string::npos) return;
  ::setenv("OMPI_ALLOW_RUN_AS_ROOT", "1", 1);
  ::setenv("OMPI_ALLOW_RUN_AS_ROOT_CONFIRM", "1", 1);
  const auto mpi = curio::testing::run_command(
      shell_quote(mpiexec) + " --oversubscribe -np 2 " + CURIO_TEST_BIN_DIR + "/curio-run " +
          shell_quote(file) + " --quiet --set datasets.tiny.path=" + (root_ / "tiny").string() +
          " --set output_dir=" + (root_ / "mpi").string(),
      root_ / "io");
  ASSERT_EQ(mpi.exit_code, 0) << mpi.all();
  for (const char* policy : {"entropypy", "entropyallpy"})
    for (const char* name : {"fold_00.csv", "fold_01.csv"})
      EXPECT_EQ(read_text(out / policy / "tiny" / name),
                read_text(root_ / "mpi" / "python_tiny" / policy / "tiny" / name))
          << policy << "/" << name;
}

TEST_F(PythonPolicyTest, NumPyImportsAndAPythonExceptionFailsOnlyItsFold) {
  const fs::path e = experiment("failing", policy("Numpy", "numpy_greedy.py", "NumpyGreedy") +
                                               policy("Fails", "failing.py", "FailsOnce"));
  const auto r = run(shell_quote(e.string()) + " --quiet --threads 1");
  EXPECT_EQ(r.exit_code, 3) << r.all();  // kExitRunFailed: some folds failed
  const fs::path out = root_ / "out" / "failing";
  EXPECT_TRUE(fs::exists(out / "numpy" / "tiny" / "fold_00.csv")) << r.all();
  EXPECT_TRUE(fs::exists(out / "numpy" / "tiny" / "fold_01.csv"));
  EXPECT_TRUE(fs::exists(out / "fails" / "tiny" / "fold_01.csv"));
  ASSERT_TRUE(fs::exists(out / "fails" / "tiny" / "fold_00.error")) << r.all();
  const std::string error = read_text(out / "fails" / "tiny" / "fold_00.error");
  EXPECT_NE(error.find("Traceback (most recent call last)"), std::string::npos) << error;
  EXPECT_NE(error.find("failing.py\", line 8, in explode"), std::string::npos) << error;
  EXPECT_NE(error.find("RuntimeError: deliberate failure in round 3"), std::string::npos) << error;
  EXPECT_NE(error.find("FailsOnce.choose() raised"), std::string::npos) << error;
}

// Issue 30: params keep YAML's types: a null is None (it was the text "~"), an integer
// beyond 64 bits is that integer (it was clamped to 2^63 - 1), and a quoted scalar is a str
// whatever it looks like, on its own and inside a list (it was retyped from its text).
TEST_F(PythonPolicyTest, ParamsKeepNullsAndBigIntegers) {
  const fs::path echo = root_ / "params_echo.json";
  const fs::path e = experiment(
      "params_echo", policy("Echo", "params_echo.py", "ParamsEcho",
                            "out: " + echo.string() +
                                ", big: 123456789012345678901, "
                                "negative: -42, nothing: null, tilde: ~, ratio: 0.25, word: abc, "
                                "quoted_int: \"12\", quoted_bool: 'true', quoted_null: '~', "
                                "quoted_list: \"[1, 2]\", mixed: [\"12\", 12, 'no', ~]"));
  const auto r = run(shell_quote(e.string()) + " --quiet --threads 1");
  ASSERT_EQ(r.exit_code, 0) << r.all();
  const nlohmann::json got = nlohmann::json::parse(read_text(echo));
  EXPECT_EQ(got["big"], (nlohmann::json{"int", "123456789012345678901"}));
  EXPECT_EQ(got["negative"], (nlohmann::json{"int", "-42"}));
  EXPECT_EQ(got["nothing"], (nlohmann::json{"NoneType", "None"}));
  EXPECT_EQ(got["tilde"], (nlohmann::json{"NoneType", "None"}));
  EXPECT_EQ(got["ratio"], (nlohmann::json{"float", "0.25"}));
  EXPECT_EQ(got["word"], (nlohmann::json{"str", "'abc'"}));
  EXPECT_EQ(got["quoted_int"], (nlohmann::json{"str", "'12'"}));
  EXPECT_EQ(got["quoted_bool"], (nlohmann::json{"str", "'true'"}));
  EXPECT_EQ(got["quoted_null"], (nlohmann::json{"str", "'~'"}));
  EXPECT_EQ(got["quoted_list"], (nlohmann::json{"str", "'[1, 2]'"}));
  EXPECT_EQ(got["mixed"], (nlohmann::json{"list", "['12', 12, 'no', None]"}));
}

// Issue 30: the round's arrays are read-only for good: a policy cannot make them writeable
// and change the engine's memory.
TEST_F(PythonPolicyTest, TheStateArraysCannotBeMadeWriteable) {
  const fs::path e = experiment("tamper", policy("Tamper", "tamper.py", "Tamper"));
  const auto r = run(shell_quote(e.string()) + " --quiet --threads 1");
  EXPECT_EQ(r.exit_code, 0) << r.all();
  const fs::path out = root_ / "out" / "tamper" / "tamper" / "tiny";
  EXPECT_TRUE(fs::exists(out / "fold_00.csv")) << r.all();
  EXPECT_FALSE(fs::exists(out / "fold_00.error")) << read_text(out / "fold_00.error");
}

// The python policy's checkpoint goes through the bounded reads like every other file: a
// directory or a named pipe is refused at once (a pipe was waited on for ever, a directory
// read as 0 bytes).
TEST_F(PythonPolicyTest, ACheckpointThatIsNotAFileIsRefusedAtOnce) {
  const fs::path folder = root_ / "ckpt_folder", pipe = root_ / "ckpt_pipe";
  fs::create_directories(folder);
  ASSERT_EQ(::mkfifo(pipe.c_str(), 0644), 0);
  for (const auto& [path, what] : {std::pair<fs::path, std::string>{folder, "is a directory"},
                                   {pipe, "is a named pipe (FIFO)"}}) {
    const auto r = run(shell_quote(experiment("ckpt_" + path.filename().string(),
                                              policy("P", "np_random.py", "NpRandom",
                                                     "seed: 1, checkpoint: " + path.string()))
                                       .string()) +
                       " --quiet");
    EXPECT_EQ(r.exit_code, 1) << r.all();
    EXPECT_NE(r.all().find("checkpoint '" + path.string() + "' " + what + ", not a checkpoint"),
              std::string::npos)
        << r.all();
  }
}

TEST_F(PythonPolicyTest, BadParamsAreLocatedErrors) {
  struct Case {
    std::string name, policy, message;
    int code;
  };
  const std::string bad = policies_dir() + "/bad.py";
  const Case cases[] = {
      {"missing_file", policy("P", "nope.py", "X"), "params.file: no such Python file", 1},
      {"missing_class", policy("P", "bad.py", "Nope"),
       "defines no class 'Nope' (its classes: NoChoose, WrongReturn, Params)", 1},
      {"no_choose", policy("P", "bad.py", "NoChoose"),
       bad + ":5: class 'NoChoose' has no choose(self, state, rng) method", 1},
      {"wrong_return", policy("P", "bad.py", "WrongReturn"),
       bad + ":14: WrongReturn.choose() returned a str; expected (target, concept)", 3},
      {"missing_params", policy("P", "bad.py", "Params"), "ValueError: params {} !=", 1},
  };
  for (const Case& c : cases) {
    const auto r = run(shell_quote(experiment(c.name, c.policy).string()) + " --quiet");
    EXPECT_EQ(r.exit_code, c.code) << c.name << ": " << r.all();
    std::string text = r.all();
    const fs::path error = root_ / "out" / c.name / "p" / "tiny" / "fold_00.error";
    if (fs::exists(error)) text += read_text(error);
    EXPECT_NE(text.find(c.message), std::string::npos) << c.name << ": " << text;
    if (c.code == 1) {
      EXPECT_NE(text.find(c.name + ".yaml:"), std::string::npos) << c.name << ": " << text;
    }
  }
  const auto r =
      run(shell_quote(experiment("typed_params", policy("P", "bad.py", "Params",
                                                        "count: 3, rate: 0.25, flag: true, "
                                                        "name: x y, items: [1, 2]"))
                          .string()) +
          " --quiet");
  EXPECT_EQ(r.exit_code, 0) << r.all();
}

double metric(const nlohmann::json& summary, const std::string& policy, const std::string& name) {
  for (const auto& e : summary["results"])
    if (e["policy"] == policy && e["metric"] == name) return e["mean"].get<double>();
  ADD_FAILURE() << "no " << name << " for " << policy;
  return -1;
}

// curio-train trains the PyTorch example through its end_episode() hook and checkpoints it
// with save_state(); evaluated from that checkpoint it beats Random (and its untrained self).
TEST_F(PythonPolicyTest, TheTrainedTorchPolicyBeatsRandom) {
  if (std::system(
          ("\"" + std::string(CURIO_TEST_PYTHON) + "\" -c 'import torch' 2>/dev/null").c_str()) !=
      0)
    GTEST_SKIP() << "PyTorch is not installed (Debian's python3-torch: scripts/setup.sh --torch)";
  const std::string file =
      std::string(CURIO_TEST_SOURCE_DIR) + "/tests/data/experiments/python_reinforce_tiny.yaml";
  const std::string ckpt = (root_ / "reinforce.ckpt").string();
  const std::string sets = " --quiet --set datasets.tiny_train.path=" + (root_ / "train").string() +
                           " --set datasets.tiny_val.path=" + (root_ / "val").string() +
                           " --set output_dir=" + (root_ / "out").string() +
                           " --set train.checkpoint=" + ckpt +
                           " --set policies.2.params.checkpoint=" + ckpt;
  const auto train = curio::testing::run_command(std::string(CURIO_TEST_BIN_DIR) + "/curio-train " +
                                                     shell_quote(file) + sets + " --allow-dirty",
                                                 root_ / "io");
  ASSERT_EQ(train.exit_code, 0) << train.all();
  ASSERT_TRUE(fs::exists(ckpt));
  const auto r = run(shell_quote(file) + sets);
  ASSERT_EQ(r.exit_code, 0) << r.all();
  const auto summary =
      nlohmann::json::parse(read_text(root_ / "out" / "python_reinforce_tiny" / "summary.json"));
  const double random = metric(summary, "Random", "R@10");
  const double untrained = metric(summary, "Untrained", "R@10");
  const double trained = metric(summary, "Trained", "R@10");
  EXPECT_GT(trained, random + 0.05) << "trained " << trained << ", random " << random;
  EXPECT_GT(trained, untrained + 0.05) << "trained " << trained << ", untrained " << untrained;
}

// curio-bench --bench P: one line with the Python policy's and the C++ plug-in's cost.
TEST_F(PythonPolicyTest, BenchPTimesAPythonPolicyBesideTheCppOne) {
  const auto r = curio::testing::run_command(
      std::string(CURIO_TEST_BIN_DIR) + "/curio-bench --bench P --quick --K 3 --max-other 100",
      root_ / "io");
  ASSERT_EQ(r.exit_code, 0) << r.all();
  bool found = false;
  std::istringstream lines(r.out);
  for (std::string line; std::getline(lines, line);) {
    const auto j = nlohmann::json::parse(line);
    if (j["bench"] != "P") continue;
    found = true;
    EXPECT_EQ(j["K"], 3);
    for (const char* key :
         {"cpp_entropy_ms_per_round", "python_ms_per_round", "python_constant_ms_per_round"})
      EXPECT_GT(j[key].get<double>(), 0.0) << key;
    EXPECT_NE(j["python_policy"].get<std::string>().find("entropy.py:Entropy"), std::string::npos);
  }
  EXPECT_TRUE(found) << r.out;
}

}  // namespace
