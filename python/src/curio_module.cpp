// SPDX-License-Identifier: MIT
// curio._curio: the engine as a Python extension (docs/python.md). The package around it
// (python/curio/__init__.py) reads results directories in Python; this file loads and runs
// experiments and provides curio.Env.
//
// Env steps one fold's episode with the engine's own dialog (EpisodeDialog, the one
// run_episode drives), the caller's action as each round's choice, so Algorithm 1 is not
// re-implemented here and an episode driven through Env is exactly the one curio-run plays
// for the same seed and choices.
#include <dlfcn.h>
#include <signal.h>

#include <atomic>
#include <cstdlib>
#include <filesystem>
#include <memory>
#include <mutex>
#include <optional>

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <curio/engine/config/experiment.hpp>
#include <curio/engine/config/path_names.hpp>
#include <curio/engine/config/tool.hpp>
#include <curio/engine/data/dataset.hpp>
#include <curio/engine/host/plugin_host.hpp>
#include <curio/engine/host/plugin_loader.hpp>
#include <curio/engine/results/layout.hpp>
#include <curio/engine/rollout/agent.hpp>
#include <curio/engine/rollout/rollout.hpp>
#include <curio/engine/run/evaluation.hpp>
#include <curio/engine/run/protocol.hpp>
#include <curio/engine/sweep/sweep.hpp>
#include <curio/errors.hpp>
#include <curio/version.hpp>

#include <curio/pybind/choice_index.hpp>
#include <curio/pybind/round_arrays.hpp>

namespace py = pybind11;
namespace fs = std::filesystem;

namespace {

// ---- Env -----------------------------------------------------------------------------------

// One fold's episode, stepped by the caller: the engine's EpisodeDialog with the choices
// given from outside (no policy), the environment's Oracle answering, so f_v, f_o, the
// dialog's end and the visual system's training after each image are run_episode's own.
class Env {
 public:
  Env(const std::string& file, const std::vector<std::string>& overrides, std::string dataset,
      int fold, int replicate)
      : experiment_(curio::load_experiment(file, overrides)),
        registry_(curio::PluginRegistry::default_directories()) {
    const curio::Experiment& e = experiment_;
    if (e.vision_pretraining.present)
      throw curio::ConfigError(file +
                               ": curio.Env does not support vision_pretraining: (Ours-Partial)");
    if (dataset.empty()) {
      if (e.evaluate.empty()) throw curio::ConfigError(file + ": evaluate: names no dataset");
      dataset = e.evaluate.front();
    }
    if (replicate < 0 || replicate >= static_cast<int>(e.seeds.size()))
      throw curio::ConfigError("replicate " + std::to_string(replicate) + ": the experiment has " +
                               std::to_string(e.seeds.size()) + " seed(s)");
    const std::string cache = (fs::path(curio::cache_directory()) / "features").string();
    vision_ = std::make_unique<curio::BoundPlugin>(registry_, curio::PluginKind::visual_system,
                                                   e.vision, "vision", e.base_dir, cache);
    oracle_ = std::make_unique<curio::BoundPlugin>(registry_, curio::PluginKind::oracle, e.oracle,
                                                   "oracle", e.base_dir, cache);
    data_ = curio::materialize_dataset(e.dataset(dataset), false);
    // The rule curio-run applies (fit_to_data included).
    const int n = curio::fold_size(e.protocol, data_.size());
    if (n == 0)
      throw curio::ConfigError(file + ": dataset '" + dataset + "' has too few images for " +
                               std::to_string(e.protocol.folds) + " folds of " +
                               std::to_string(e.protocol.images_per_fold));
    if (fold < 0 || fold >= e.protocol.folds)
      throw curio::ConfigError("fold " + std::to_string(fold) + ": the protocol has " +
                               std::to_string(e.protocol.folds) + " folds");
    split_ = curio::fold_images(e.protocol.folds, n, fold);
    seed_ = curio::evaluation_fold_seed(e.seeds[static_cast<size_t>(replicate)], data_.name, fold);
    options_ = curio::rollout_options(e);
    options_.question_bound = false;  // the bound asks the Oracle only; no memory changes
  }

  py::tuple reset(std::optional<uint64_t> seed) {
    const auto busy = claim("reset");
    close_episode();
    const uint64_t s = seed.value_or(seed_);
    arrays_ = std::make_unique<curio::python::RoundArrays>();
    vision_instance_ = vision_->make_vision(s, *data_.schema);
    oracle_instance_ = oracle_->make_oracle(s);
    curio::call_plugin(vision_->name(), "prepare", [&] { vision_instance_->prepare(data_.view); });
    agent_ = {nullptr, vision_instance_.get(), "curio.Env", vision_->name()};
    env_ = {&data_, oracle_instance_.get(), oracle_->name()};
    image_ = -1;
    recall_ = total_reward_ = 0.0;
    finals_.clear();
    {
      py::gil_scoped_release release;
      dialog_ =
          std::make_unique<curio::EpisodeDialog>(*data_.schema, agent_, options_, num_images(), s);
      advance();
    }
    return py::make_tuple(observation(), round_info());
  }

  py::tuple step(const py::object& action) {
    const auto busy = claim("step");
    if (!arrays_) throw std::runtime_error("curio.Env.step() before reset()");
    const curio::QuestionChoice c = parse_action(action);
    if (!dialog_) throw std::runtime_error("curio.Env.step(): the episode is over; call reset()");
    check_legal(c);
    curio::RoundRecord r;
    {
      py::gil_scoped_release release;
      const curio::Question& q = dialog_->ask(c);
      r = dialog_->answer(env_.answer(q, env_.truth(index())));
      curio::RoundOutcome outcome;
      outcome.question = dialog_->last_question();
      outcome.answer = dialog_->last_answer();
      arrays_->observe(outcome);
      recall_ = r.recall;
      advance();
    }
    total_reward_ += r.reward;
    py::dict info = round_info();
    info["question"] = r.question;
    info["answer"] = r.answer;
    info["valid"] = r.kind == curio::ReplyKind::answer;
    return py::make_tuple(observation(), r.reward, !dialog_, false, info);
  }

  void close() {
    const auto busy = claim("close");
    close_episode();
  }

  int num_images() const { return static_cast<int>(split_.fold.size()); }
  int rounds() const { return options_.dialog.rounds; }
  uint64_t seed() const { return seed_; }
  std::string dataset() const { return data_.name; }
  std::vector<std::string> concepts() const {
    std::vector<std::string> out;
    for (const auto& c : data_.schema->concepts) out.push_back(c.name);
    return out;
  }

 private:
  // step() and reset() let go of the GIL while the engine works, so a second Python thread
  // could enter this Env in the middle of a round (and corrupt its memory). It is refused.
  std::unique_lock<std::mutex> claim(const char* what) {
    std::unique_lock<std::mutex> lock(busy_, std::try_to_lock);
    if (!lock.owns_lock())
      throw std::runtime_error(std::string("curio.Env.") + what +
                               "(): another thread is inside this Env; an Env is one episode, "
                               "stepped by one thread at a time (make one Env per thread)");
    return lock;
  }

  void close_episode() {
    dialog_.reset();
    arrays_.reset();
  }

  int index() const { return split_.fold[static_cast<size_t>(image_)]; }

  // On to the next choice: images whose dialog is over are ended (the visual system trains)
  // and the next begun, until one waits for a question or the episode is over (dialog_ null).
  void advance() {
    while (image_ < 0 || dialog_->done()) {
      if (image_ >= 0) {
        finals_.push_back(dialog_->record(options_.dialog.rounds).recall);
        dialog_->end_image();
      }
      if (++image_ == num_images()) {
        dialog_->end_episode();
        dialog_.reset();
        return;
      }
      dialog_->begin_image(env_.image(index()), &env_.truth(index()), index());
      arrays_->begin_image();
    }
  }

  void check_legal(const curio::QuestionChoice& c) {
    const curio::GraphMemory& m = dialog_->memory();
    const int objects = m.num_objects(), concepts = m.num_concepts();
    if (c.target < 0 || c.target >= objects || c.concept_index < 0 || c.concept_index >= concepts ||
        c.reference < -1 || c.reference >= objects || c.reference == c.target)
      throw py::value_error("curio.Env.step(): illegal action (" + std::to_string(c.target) + ", " +
                            std::to_string(c.concept_index) + ", " + std::to_string(c.reference) +
                            ") for " + std::to_string(objects) + " objects and " +
                            std::to_string(concepts) + " concepts");
  }

  py::object observation() {
    if (!dialog_) return py::none();
    const curio::RoundState s = dialog_->state();
    arrays_->fill(s);
    // Copies: an RL library may keep observations (replay buffers), and the arrays are
    // refilled in place every round.
    const auto copy = [](const py::object& a) { return a.attr("copy")(); };
    py::dict obs;
    obs["beliefs"] = copy(arrays_->beliefs);
    obs["entropy"] = copy(arrays_->entropy);
    obs["source"] = copy(arrays_->source);
    obs["known"] = copy(arrays_->known);
    obs["visual"] = copy(arrays_->visual);
    obs["boxes"] = copy(arrays_->boxes);
    obs["num_states"] = copy(arrays_->num_states);
    obs["refused"] = copy(arrays_->refused);
    obs["round"] = s.round;
    obs["budget"] = s.budget;
    obs["num_objects"] = s.memory->num_objects();
    obs["num_concepts"] = s.memory->num_concepts();
    return std::move(obs);
  }

  py::dict round_info() {
    py::dict info;
    info["image"] = std::min(image_, num_images() - 1);
    info["recall"] = recall_;
    info["total_reward"] = total_reward_;
    // What curio-run's fold CSV holds: S_T of every image.
    if (!dialog_) info["final_recalls"] = finals_;
    return info;
  }

  static curio::QuestionChoice parse_action(const py::object& a) {
    if (!py::isinstance<py::sequence>(a) || py::isinstance<py::str>(a))
      throw py::type_error("curio.Env.step(action): action is (target, concept[, reference])");
    const py::sequence seq = py::reinterpret_borrow<py::sequence>(a);
    if (seq.size() != 2 && seq.size() != 3)
      throw py::type_error("curio.Env.step(action): action is (target, concept[, reference])");
    const std::string where = "curio.Env.step(action)";
    curio::QuestionChoice c;
    c.target = curio::python::choice_index(seq[0], where, "target");
    c.concept_index = curio::python::choice_index(seq[1], where, "concept");
    c.reference = seq.size() == 3 && !seq[2].is_none()
                      ? curio::python::choice_index(seq[2], where, "reference")
                      : -1;
    return c;
  }

  curio::Experiment experiment_;
  curio::PluginRegistry registry_;
  std::unique_ptr<curio::BoundPlugin> vision_, oracle_;
  curio::Dataset data_;
  curio::FoldImages split_;
  uint64_t seed_ = 0;
  curio::RolloutOptions options_;
  std::unique_ptr<curio::python::RoundArrays> arrays_;
  curio::PluginPtr<curio::VisualSystem> vision_instance_;
  curio::PluginPtr<curio::Oracle> oracle_instance_;
  curio::Agent agent_;
  curio::Environment env_;
  std::unique_ptr<curio::EpisodeDialog>
      dialog_;      ///< null before reset and once the episode is over
  int image_ = -1;  ///< the image of the episode being played
  double recall_ = 0.0, total_reward_ = 0.0;
  std::vector<double> finals_;  ///< S_T of each image ended
  std::mutex busy_;             ///< held by the thread inside step(), reset() or close()
};

// ---- experiments ---------------------------------------------------------------------------

py::dict describe(const curio::Experiment& e) {
  py::dict d;
  d["file"] = e.file;
  d["name"] = e.name;
  d["output_dir"] = e.output_dir;
  d["results_dir"] = (fs::path(e.output_dir) / e.name).string();
  d["seeds"] = e.seeds;
  d["evaluate"] = e.evaluate;
  py::list labels;
  for (const auto& p : e.policies) labels.append(p.label);
  d["policies"] = labels;
  d["folds"] = e.protocol.folds;
  d["images_per_fold"] = e.protocol.images_per_fold;
  d["rounds"] = e.protocol.rounds;
  d["sweep"] = e.sweep.present;
  d["train"] = e.policy_training.present;
  return d;
}

// Ctrl-C during curio.run: Python's own handler only sets a flag that nothing reads while
// the engine works, so the run would go on to its end. For the call's length SIGINT sets
// this instead: no fold starts after it, and the call raises KeyboardInterrupt.
std::atomic<bool> g_stop_run{false};
extern "C" void stop_run_on_sigint(int) { g_stop_run = true; }

int run(const std::string& file, const std::vector<std::string>& overrides, int threads,
        bool progress, bool force, bool resume) {
  const curio::Experiment e = curio::load_experiment(file, overrides);
  curio::setup_logging(progress ? "info" : "warn");
  curio::RunOptions options;
  options.threads = threads;
  options.progress = progress;
  options.force = force;
  options.resume = resume;
  options.stop = &g_stop_run;
  g_stop_run = false;
  struct sigaction mine {
  }, previous{};
  mine.sa_handler = stop_run_on_sigint;
  sigemptyset(&mine.sa_mask);
  ::sigaction(SIGINT, &mine, &previous);
  struct Restore {
    struct sigaction* previous;
    ~Restore() { ::sigaction(SIGINT, previous, nullptr); }
  } restore{&previous};
  try {
    // The folds run on the engine's threads; Python policies take the GIL per call.
    py::gil_scoped_release release;
    return e.sweep.present ? curio::run_sweep(file, overrides, options)
                           : curio::run_experiment(e, options);
  } catch (const curio::RunInterrupted& stopped) {
    // curio.run (curio/__init__.py) words it for a Python caller, as every other message.
    PyErr_SetString(PyExc_KeyboardInterrupt, stopped.what());
    throw py::error_already_set();
  }
}

// Where this module's build or install keeps the plug-ins: the tools find them beside
// their executable, and a Python process's executable is python3.
void default_plugin_path() {
  if (const char* p = std::getenv("CURIO_PLUGIN_PATH"); p && *p) return;
  Dl_info info{};
  if (dladdr(reinterpret_cast<void*>(&default_plugin_path), &info) == 0 ||
      info.dli_fname == nullptr)
    return;
  // <build>/python/curio, or <prefix>/lib/python3.X/dist-packages/curio when installed.
  const fs::path here = fs::path(info.dli_fname).parent_path();
  for (const fs::path& d : {here / ".." / ".." / "plugins", here / "plugins",
                            here / ".." / ".." / ".." / "curio" / "plugins"})
    if (fs::is_directory(d)) {
      ::setenv("CURIO_PLUGIN_PATH", fs::weakly_canonical(d).c_str(), 0);
      return;
    }
}

}  // namespace

PYBIND11_MODULE(_curio, m) {
  m.doc() = "curio's engine: experiments, runs and the Gymnasium-style Env (docs/python.md)";
  default_plugin_path();
  static py::exception<curio::Error> error(m, "Error", PyExc_RuntimeError);
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const curio::Error& e) {
      PyErr_SetString(error.ptr(), e.what());
    }
  });
  m.attr("__version__") = CURIO_VERSION_STRING;
  m.def(
      "load_experiment",
      [](const std::string& file, const std::vector<std::string>& overrides) {
        return describe(curio::load_experiment(file, overrides));
      },
      py::arg("file"), py::arg("overrides") = std::vector<std::string>{},
      "the experiment after extends and --set style overrides (key=value), as a dict");
  m.def("run_experiment", &run, py::arg("file"), py::arg("overrides") = std::vector<std::string>{},
        py::arg("threads") = -1, py::arg("progress") = true, py::arg("force") = false,
        py::arg("resume") = false, "what curio-run does; returns the number of failed folds");

  // The results layout, from the one module every C++ writer and reader uses, so that the
  // Python reader cannot drift from it (curio/engine/results/layout.hpp).
  m.def(
      "_unit_directory",
      [](const std::string& results, const std::string& label, const std::string& dataset,
         const std::string& replicate) {
        return curio::unit_directory(results, label, dataset, replicate).string();
      },
      py::arg("results"), py::arg("label"), py::arg("dataset"), py::arg("replicate") = "");
  m.def("_label_directory", &curio::label_directory, py::arg("label"));
  m.def("_fold_file_name", &curio::fold_file_name, py::arg("fold"));
  m.def("_fold_error_name", &curio::fold_error_name, py::arg("fold"));

  py::class_<Env>(m, "Env", "one fold's episode of an experiment, driven round by round")
      .def(py::init<const std::string&, const std::vector<std::string>&, std::string, int, int>(),
           py::arg("file"), py::arg("overrides") = std::vector<std::string>{},
           py::arg("dataset") = "", py::arg("fold") = 0, py::arg("replicate") = 0)
      .def(
          "reset",
          [](Env& env, std::optional<uint64_t> seed, const py::object&) { return env.reset(seed); },
          py::arg("seed") = py::none(), py::arg("options") = py::none(),
          "starts the episode: (observation, info); seed defaults to curio-run's fold seed")
      .def("step", &Env::step, py::arg("action"),
           "(target, concept[, reference]) -> (observation, reward, terminated, truncated, info)")
      .def("close", &Env::close)
      .def_property_readonly("num_images", &Env::num_images)
      .def_property_readonly("rounds", &Env::rounds)
      .def_property_readonly("seed", &Env::seed)
      .def_property_readonly("dataset", &Env::dataset)
      .def_property_readonly("concepts", &Env::concepts);
}
