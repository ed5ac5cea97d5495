// SPDX-License-Identifier: MIT
// The python policy: a question policy written as a Python class (docs/python.md).
//
//   {label: Mine, type: python, params: {file: my_policy.py, class: MyPolicy, any: 1}}
//
// The class is built as cls(params) with every key besides file, class and checkpoint
// (scalars typed as YAML reads them), and is called as the Policy interface is:
// begin_episode(info), begin_image(num_objects, num_concepts), choose(state, rng) ->
// (target, concept[, reference]), observe(outcome), end_episode(); optionally
// training_stats() -> dict, save_state() -> bytes, load_state(bytes). Class attributes
// asks_one_hop (default True) and trainable (default False) are its traits. `state` holds
// the round as read-only NumPy arrays (round_arrays.hpp); `rng` is the episode's curio::Rng
// itself, so that a Python policy can draw exactly what a C++ one draws.
//
// CPython is embedded once per process and never finalised (extension modules such as
// NumPy and torch do not survive a finalise and re-initialise). Each call takes the GIL and
// releases it on return, so curio-run's fold threads interleave their Python calls; inside
// a Python process (the curio module) the host interpreter is used instead.
#include <dlfcn.h>

#include <cctype>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <optional>
#include <sstream>

#include <pybind11/embed.h>
#include <pybind11/numpy.h>
#include <pybind11/stl.h>

#include <curio/io/bounded_read.hpp>
#include <curio/io/number_text.hpp>
#include <curio/param_table.hpp>
#include <curio/plugin.hpp>

#include <curio/pybind/choice_index.hpp>
#include <curio/pybind/round_arrays.hpp>

namespace {

namespace py = pybind11;
namespace fs = std::filesystem;

// ---- the interpreter ----------------------------------------------------------------------

// What the Python side sees of curio: the episode's Rng, the round and its outcome. The
// objects live as long as the process (never destroyed: no Python call may run during
// static destruction), one set of classes for every policy instance.
struct RngRef {
  curio::Rng* rng = nullptr;
  curio::Rng& get() const {
    if (rng == nullptr) throw std::runtime_error("rng is only valid during choose()");
    return *rng;
  }
};

struct StateRef {
  curio::python::RoundArrays* arrays = nullptr;
  const curio::RoundState* round = nullptr;
  const curio::RoundState& get() const {
    if (round == nullptr) throw std::runtime_error("state is only valid during choose()");
    return *round;
  }
};

struct OutcomeRef {
  int target = 0, concept_index = 0, reference = -1;
  std::string question, answer, kind;
  bool valid = false, dialog_over = false;
  double reward = 0.0, recall = 0.0;
};

std::string text_of(const curio::Question* q) { return q ? q->text : std::string(); }

void define_rng(py::module_& m) {
  py::class_<RngRef>(m, "Rng", "curio's random-number generator for this round (curio/rng.hpp)")
      .def(
          "uniform", [](const RngRef& r) { return r.get().uniform(); }, "uniform in [0, 1)")
      .def("uniform", [](const RngRef& r, double lo, double hi) { return r.get().uniform(lo, hi); })
      .def(
          "below",
          [](const RngRef& r, int n) {
            if (n <= 0) throw py::value_error("below(n): n must be positive");
            return r.get().below(n);
          },
          "uniform integer in [0, n)")
      .def("normal", [](const RngRef& r) { return r.get().normal(); })
      .def("next_u64", [](const RngRef& r) { return r.get().next_u64(); })
      .def(
          "categorical",
          [](const RngRef& r, py::array_t<double, py::array::c_style | py::array::forcecast> w) {
            if (w.ndim() != 1 || w.size() == 0)
              throw py::value_error("categorical(weights): a non-empty 1-D sequence of weights");
            struct View {
              const double* b;
              const double* e;
              const double* begin() const { return b; }
              const double* end() const { return e; }
              size_t size() const { return static_cast<size_t>(e - b); }
            } view{w.data(), w.data() + w.size()};
            return r.get().categorical(view);
          },
          "index drawn in proportion to non-negative weights (uniform when all are zero)");
}

void define_round_state(py::module_& m) {
  py::class_<StateRef>(m, "RoundState", "round t of the dialog on one image (curio::RoundState)")
      .def_property_readonly("beliefs", [](const StateRef& s) { return s.arrays->beliefs; })
      .def_property_readonly("entropy", [](const StateRef& s) { return s.arrays->entropy; })
      .def_property_readonly("source", [](const StateRef& s) { return s.arrays->source; })
      .def_property_readonly("known", [](const StateRef& s) { return s.arrays->known; })
      .def_property_readonly("visual", [](const StateRef& s) { return s.arrays->visual; })
      .def_property_readonly("boxes", [](const StateRef& s) { return s.arrays->boxes; })
      .def_property_readonly("num_states", [](const StateRef& s) { return s.arrays->num_states; })
      .def_property_readonly("refused", [](const StateRef& s) { return s.arrays->refused; })
      .def_property_readonly("round", [](const StateRef& s) { return s.get().round; })
      .def_property_readonly("budget", [](const StateRef& s) { return s.get().budget; })
      .def_property_readonly("num_objects",
                             [](const StateRef& s) { return s.get().memory->num_objects(); })
      .def_property_readonly("num_concepts",
                             [](const StateRef& s) { return s.get().memory->num_concepts(); })
      .def_property_readonly("image_width", [](const StateRef& s) { return s.get().image_width; })
      .def_property_readonly("image_height", [](const StateRef& s) { return s.get().image_height; })
      .def_property_readonly("last_question",
                             [](const StateRef& s) { return text_of(s.get().last_question); })
      .def_property_readonly("last_answer",
                             [](const StateRef& s) {
                               return s.get().last_answer ? s.get().last_answer->text()
                                                          : std::string();
                             })
      .def(
          "question",
          [](const StateRef& s, int t, int c, int r) {
            const curio::RoundState& st = s.get();
            if (st.composer == nullptr) throw std::runtime_error("no composer in this round");
            return st.composer->compose({t, c, r}).text;
          },
          py::arg("target"), py::arg("concept"), py::arg("reference") = -1,
          "the question the engine would ask for this choice")
      .def(
          "is_refused",
          [](const StateRef& s, int t, int c, int r) {
            return s.arrays->refused_question(s.get(), {t, c, r});
          },
          py::arg("target"), py::arg("concept"), py::arg("reference") = -1,
          "whether this choice words a question the Oracle already refused on this image");
}

void define_classes(py::module_& m) {
  define_rng(m);
  define_round_state(m);
  py::class_<OutcomeRef>(m, "RoundOutcome", "the reply and reward of the round just chosen")
      .def_readonly("target", &OutcomeRef::target)
      .def_readonly("concept", &OutcomeRef::concept_index)
      .def_readonly("reference", &OutcomeRef::reference)
      .def_readonly("question", &OutcomeRef::question)
      .def_readonly("answer", &OutcomeRef::answer)
      .def_readonly("kind", &OutcomeRef::kind)
      .def_readonly("valid", &OutcomeRef::valid)
      .def_readonly("reward", &OutcomeRef::reward)
      .def_readonly("recall", &OutcomeRef::recall)
      .def_readonly("dialog_over", &OutcomeRef::dialog_over);
}

// The process-wide Python side of the plug-in, built once under the GIL.
struct Interpreter {
  py::module_* host = nullptr;  // the classes above
  py::dict* modules = nullptr;  // policy files loaded so far, by absolute path
  py::object* format_exception = nullptr;
  py::object* namespace_type = nullptr;
};

Interpreter& interpreter() {
  static Interpreter it;
  static std::once_flag once;
  std::call_once(once, [] {
    const bool hosted = Py_IsInitialized() != 0;
    if (!hosted) {
      // A plug-in is dlopen'ed RTLD_LOCAL, so the libpython it links stays local to it, and
      // NumPy's extension modules (which do not link libpython) could not resolve its
      // symbols. Reopening the loaded libpython RTLD_GLOBAL makes them visible to every
      // later dlopen, extension modules included.
      Dl_info info{};
      if (dladdr(reinterpret_cast<void*>(&Py_IsInitialized), &info) == 0 ||
          info.dli_fname == nullptr ||
          dlopen(info.dli_fname, RTLD_NOW | RTLD_GLOBAL | RTLD_NOLOAD) == nullptr)
        throw std::runtime_error(std::string("cannot make libpython's symbols global: ") +
                                 (dlerror() ? dlerror() : "not found"));
    }
    {
      // The classes registered in the interpreter point into this file's code: it must stay
      // loaded until the process ends, whoever dlclose()s it.
      Dl_info self{};
      if (dladdr(reinterpret_cast<void*>(&interpreter), &self) != 0 && self.dli_fname != nullptr)
        dlopen(self.dli_fname, RTLD_NOW | RTLD_NODELETE | RTLD_NOLOAD);
    }
    // curio keeps its own signal handling (Ctrl-C stops a run as it always did), and the
    // tool's folder has no business on sys.path.
    if (!hosted) py::initialize_interpreter(false, 0, nullptr, false);
    {
      py::gil_scoped_acquire gil;
      it.host =
          new py::module_(py::reinterpret_steal<py::module_>(PyModule_New("curio_policy_host")));
      define_classes(*it.host);
      it.modules = new py::dict();
      it.format_exception =
          new py::object(py::module_::import("traceback").attr("format_exception"));
      it.namespace_type = new py::object(py::module_::import("types").attr("SimpleNamespace"));
    }
    // Initialising left this thread holding the GIL; every call takes it as it needs it.
    if (!hosted) PyEval_SaveThread();
  });
  return it;
}

// The Python error being handled, as Python prints it (the traceback names file:line).
std::string python_error(py::error_already_set& e) {
  try {
    std::string out;
    const py::object lines = (*interpreter().format_exception)(e.type(), e.value(), e.trace());
    for (const auto& line : lines) out += line.cast<std::string>();
    while (!out.empty() && out.back() == '\n') out.pop_back();
    return "\n" + out;
  } catch (...) {
    return std::string(" ") + e.what();  // after "failed:", as the traceback's newline is
  }
}

// "file:line" of a Python function or method, for messages about what it returned.
std::string where_of(const py::handle& fn) {
  try {
    py::object f = py::reinterpret_borrow<py::object>(fn);
    if (py::hasattr(f, "__func__")) f = f.attr("__func__");
    const py::object code = f.attr("__code__");
    return code.attr("co_filename").cast<std::string>() + ":" +
           std::to_string(code.attr("co_firstlineno").cast<int>());
  } catch (...) {
    PyErr_Clear();
    return "?";
  }
}

// ---- the policy ------------------------------------------------------------------------------

class PythonPolicy final : public curio::Policy {
 public:
  PythonPolicy() {
    params_.path("file", &file_, "the Python file that defines the policy class", true)
        .text("class", &class_, "the policy class in that file", true)
        .path("checkpoint", &checkpoint_,
              "load_state() from this file (what curio-train wrote) before the first episode")
        .any_other("any other key: passed to the class's constructor in its params dict");
  }
  ~PythonPolicy() override {
    if (!Py_IsInitialized()) return;
    py::gil_scoped_acquire gil;
    object_ = py::object();
    for (auto* f : {&begin_episode_, &begin_image_, &choose_, &observe_, &end_episode_,
                    &training_stats_, &save_state_, &load_state_})
      *f = py::object();
    state_obj_ = rng_obj_ = outcome_obj_ = py::object();
    arrays_.reset();
  }

  std::vector<curio::ParamSpec> param_specs() const override { return params_.specs(); }

  void configure(const curio::PluginConfig& config) override {
    params_.configure(config);
    std::error_code ec;
    if (!fs::is_regular_file(file_, ec))
      throw config.error("file", "no such Python file '" + file_ + "'");
    Interpreter& it = interpreter();
    py::gil_scoped_acquire gil;
    try {
      const py::object cls = policy_class(config, it);
      object_ = cls(constructor_params(config));
      bind_methods(config);
      arrays_ = std::make_unique<curio::python::RoundArrays>();
      state_obj_ = py::cast(StateRef{arrays_.get(), nullptr});
      rng_obj_ = py::cast(RngRef{});
      outcome_obj_ = py::cast(OutcomeRef{});
      namespace_type_ = *it.namespace_type;
      if (!checkpoint_.empty()) load_checkpoint(config);
    } catch (py::error_already_set& e) {
      throw config.error(
          "class", "loading class '" + class_ + "' from '" + file_ + "' failed:" + python_error(e));
    }
  }

  void begin_episode(const curio::EpisodeInfo& e) override {
    if (!begin_episode_) return;
    guarded("begin_episode", [&] {
      begin_episode_(namespace_type_(py::arg("num_images") = e.num_images,
                                     py::arg("training") = e.training, py::arg("seed") = e.seed));
    });
  }

  void begin_image(int objects, int concepts) override {
    guarded("begin_image", [&] {
      arrays_->begin_image();
      if (begin_image_) begin_image_(objects, concepts);
    });
  }

  curio::QuestionChoice choose(const curio::RoundState& s, curio::Rng& rng) override {
    curio::QuestionChoice c;
    guarded("choose", [&] {
      arrays_->fill(s);
      StateRef& state = state_obj_.cast<StateRef&>();
      RngRef& r = rng_obj_.cast<RngRef&>();
      state.round = &s;
      r.rng = &rng;
      struct Reset {  // a policy that keeps state or rng past the call gets an error, not UB
        StateRef& s;
        RngRef& r;
        ~Reset() { s.round = nullptr, r.rng = nullptr; }
      } reset{state, r};
      const py::object out = choose_(state_obj_, rng_obj_);
      c = parse_choice(out);
    });
    return c;
  }

  void observe(const curio::RoundOutcome& o) override {
    guarded("observe", [&] {
      arrays_->observe(o);
      if (!observe_) return;
      OutcomeRef& out = outcome_obj_.cast<OutcomeRef&>();
      if (o.question) {
        out.target = o.question->choice.target;
        out.concept_index = o.question->choice.concept_index;
        out.reference = o.question->choice.reference;
        out.question = o.question->text;
      }
      if (o.answer) {
        out.answer = o.answer->text();
        out.kind = curio::reply_kind_name(o.answer->kind);
        out.valid = o.answer->valid();
      }
      out.reward = o.reward;
      out.recall = o.recall;
      out.dialog_over = o.dialog_over;
      observe_(outcome_obj_);
    });
  }

  void end_episode() override {
    if (end_episode_) guarded("end_episode", [&] { end_episode_(); });
  }

  std::vector<std::pair<std::string, double>> training_stats() const override {
    std::vector<std::pair<std::string, double>> out;
    if (!training_stats_) return out;
    guarded("training_stats", [&] {
      const py::object r = training_stats_();
      if (r.is_none()) return;
      if (!py::isinstance<py::dict>(r))
        throw std::runtime_error(where_of(training_stats_) + ": " + class_name_ +
                                 ".training_stats() must return a dict of name: number");
      for (const auto& kv : r.cast<py::dict>())
        out.emplace_back(py::str(kv.first).cast<std::string>(), kv.second.cast<double>());
    });
    return out;
  }

  curio::PolicyTraits traits() const override { return traits_; }

  std::string save_state() const override {
    std::string out;
    if (!save_state_) return out;
    guarded("save_state", [&] {
      const py::object r = save_state_();
      if (!py::isinstance<py::bytes>(r))
        throw std::runtime_error(
            where_of(save_state_) + ": " + class_name_ + ".save_state() must return bytes, not " +
            py::str(py::type::handle_of(r).attr("__name__")).cast<std::string>());
      out = r.cast<std::string>();
    });
    return out;
  }

  void load_state(const std::string& bytes) override {
    if (!load_state_) return;
    guarded("load_state", [&] { load_state_(py::bytes(bytes)); });
  }

 private:
  std::string file_, class_, checkpoint_;
  curio::ParamTable params_;  // after the members it sets

  // The class `class` of the module `file` (loaded once per process), checked to be a class
  // with a choose() method; sets where_ and class_name_. Under the GIL.
  py::object policy_class(const curio::PluginConfig& config, Interpreter& it) {
    const std::string key = fs::absolute(file_).lexically_normal().string();
    py::object module;
    if (it.modules->contains(key)) {
      module = (*it.modules)[py::str(key)];
    } else {
      module = load_module(key);
      (*it.modules)[py::str(key)] = module;
    }
    if (!py::hasattr(module, class_.c_str())) {
      std::string names;
      for (const auto& kv : module.attr("__dict__").cast<py::dict>())
        if (PyType_Check(kv.second.ptr()) &&
            py::getattr(kv.second, "__module__", py::none()).equal(module.attr("__name__")))
          names += (names.empty() ? "" : ", ") + kv.first.cast<std::string>();
      throw config.error("class", "'" + file_ + "' defines no class '" + class_ + "'" +
                                      (names.empty() ? "" : " (its classes: " + names + ")"));
    }
    const py::object cls = module.attr(class_.c_str());
    const std::string cls_where = class_where(cls, key);
    if (!PyType_Check(cls.ptr()))
      throw config.error("class", cls_where + ": '" + class_ + "' is not a class");
    if (!py::hasattr(cls, "choose") || !PyCallable_Check(cls.attr("choose").ptr()))
      throw config.error(
          "class", cls_where + ": class '" + class_ + "' has no choose(self, state, rng) method");
    where_ = cls_where;
    class_name_ = class_;
    return cls;
  }

  // Every key besides the plug-in's own, for the class's constructor: a quoted scalar as
  // str, anything else as YAML reads it.
  static py::dict constructor_params(const curio::PluginConfig& config) {
    py::dict params;
    const py::object yaml_load = yaml_loader();
    for (const auto& [name, value] : config.values)
      if (name != "file" && name != "class" && name != "checkpoint")
        params[py::str(name)] = value.quoted ? py::str(value.text) : typed(value.text, yaml_load);
    return params;
  }

  // The instance's methods (each optional but choose) and its traits.
  void bind_methods(const curio::PluginConfig& config) {
    const auto method = [&](const char* name) {
      return py::hasattr(object_, name) ? object_.attr(name) : py::object();
    };
    choose_ = method("choose");
    begin_episode_ = method("begin_episode");
    begin_image_ = method("begin_image");
    observe_ = method("observe");
    end_episode_ = method("end_episode");
    training_stats_ = method("training_stats");
    save_state_ = method("save_state");
    load_state_ = method("load_state");
    traits_.asks_one_hop = py::bool_(py::getattr(object_, "asks_one_hop", py::bool_(true)));
    traits_.trainable = py::bool_(py::getattr(object_, "trainable", py::bool_(false)));
    traits_.batch_trainable = false;
    if (traits_.trainable && (!save_state_ || !load_state_))
      throw config.error("class", where_ +
                                      ": a trainable class needs save_state() and "
                                      "load_state() (curio-train checkpoints them)");
  }

  // params.checkpoint, through the bounded reads (docs/reliability.md): a FIFO would block
  // for ever, /dev/zero grow without limit, a directory read as 0 bytes.
  void load_checkpoint(const curio::PluginConfig& config) {
    std::string bytes;
    try {
      bytes = curio::read_regular_file(checkpoint_, curio::kMaxCheckpointBytes, "checkpoint",
                                       "a checkpoint");
    } catch (const curio::Error& e) {
      throw config.error("checkpoint", e.what());
    }
    if (!load_state_)
      throw config.error("checkpoint",
                         where_ + ": class '" + class_ + "' has no load_state(self, data) method");
    load_state_(py::bytes(bytes));
  }

  // Runs `body` under the GIL; a Python exception becomes a C++ one carrying its traceback
  // (the host turns it into the fold's failure).
  template <class F>
  void guarded(const char* what, F&& body) const {
    py::gil_scoped_acquire gil;
    try {
      body();
    } catch (py::error_already_set& e) {
      throw std::runtime_error(class_name_ + "." + what + "() raised (class at " + where_ +
                               "):" + python_error(e));
    } catch (py::cast_error& e) {
      throw std::runtime_error(class_name_ + "." + what + "(): " + e.what());
    }
  }

  static py::object load_module(const std::string& path) {
    const py::module_ util = py::module_::import("importlib.util");
    const py::module_ sys = py::module_::import("sys");
    // Sibling files of the policy import as modules, as when the file is run as a script.
    const py::str dir(fs::path(path).parent_path().string());
    py::list sys_path = sys.attr("path");
    if (!sys_path.contains(dir)) sys_path.insert(0, dir);
    std::string name = "curio_policy_" + fs::path(path).stem().string();
    for (char& ch : name)
      if (!std::isalnum(static_cast<unsigned char>(ch))) ch = '_';
    const py::object spec = util.attr("spec_from_file_location")(name, path);
    const py::object module = util.attr("module_from_spec")(spec);
    // Registered before it runs, as import does, so that dataclasses and pickle find it.
    sys.attr("modules")[py::str(name)] = module;
    spec.attr("loader").attr("exec_module")(module);
    return module;
  }

  static std::string class_where(const py::object& cls, const std::string& file) {
    try {
      const py::object lines = py::module_::import("inspect").attr("getsourcelines")(cls);
      return file + ":" + std::to_string(lines.cast<py::tuple>()[1].cast<int>());
    } catch (py::error_already_set&) {
      return file;
    }
  }

  static py::object yaml_loader() {
    try {
      return py::module_::import("yaml").attr("safe_load");
    } catch (py::error_already_set&) {
      return py::none();
    }
  }

  // A plain YAML scalar as YAML types it (true -> True, 3 -> 3, 0.5 -> 0.5), a list or
  // mapping as its value (the host keeps quoted scalars inside it quoted, so "12" in a list
  // stays a str); plain text where PyYAML is missing. Quoted scalars never come here.
  static py::object typed(const std::string& text, const py::object& yaml_load) {
    if (text == "true" || text == "True") return py::bool_(true);
    if (text == "false" || text == "False") return py::bool_(false);
    // YAML's null (the host hands it over as "~"): None, not the text "~".
    if (text == "~" || text == "null" || text == "Null" || text == "NULL") return py::none();
    // Every decimal integer exactly, beyond 64 bits too (strtoll clamped 20 digits).
    const size_t digits_from = !text.empty() && (text[0] == '-' || text[0] == '+') ? 1 : 0;
    if (text.size() > digits_from &&
        text.find_first_not_of("0123456789", digits_from) == std::string::npos)
      return py::reinterpret_steal<py::object>(PyLong_FromString(text.c_str(), nullptr, 10));
    if (const std::optional<double> d = curio::parse_number_text(text)) return py::float_(*d);
    if (!yaml_load.is_none() && !text.empty() && (text.front() == '[' || text.front() == '{'))
      return yaml_load(text);
    return py::str(text);
  }

  curio::QuestionChoice parse_choice(const py::object& out) const {
    const auto fail = [&](const std::string& why) {
      return std::runtime_error(where_of(choose_) + ": " + class_name_ + ".choose() returned " +
                                why +
                                "; expected (target, concept) or (target, concept, "
                                "reference) of ints, reference None or -1 for none");
    };
    if (!py::isinstance<py::tuple>(out) && !py::isinstance<py::list>(out))
      throw fail("a " + py::str(py::type::handle_of(out).attr("__name__")).cast<std::string>());
    const py::sequence seq = py::reinterpret_borrow<py::sequence>(out);
    if (seq.size() != 2 && seq.size() != 3) throw fail(std::to_string(seq.size()) + " values");
    const std::string where = where_of(choose_) + ": " + class_name_ + ".choose()";
    const auto as_int = [&](py::handle h, const char* what) {
      try {
        return curio::python::choice_index(h, where, what);
      } catch (const py::builtin_exception& e) {
        // "<where>: target must be an int, got ..." read as "returned a target that ..."
        throw fail(std::string("a ") + what + " that " +
                   std::string(e.what()).substr(where.size() + 2 + std::strlen(what) + 1));
      }
    };
    curio::QuestionChoice c;
    c.target = as_int(seq[0], "target");
    c.concept_index = as_int(seq[1], "concept");
    c.reference = seq.size() == 3 && !seq[2].is_none() ? as_int(seq[2], "reference") : -1;
    return c;
  }

  py::object object_, begin_episode_, begin_image_, choose_, observe_, end_episode_,
      training_stats_, save_state_, load_state_;
  py::object state_obj_, rng_obj_, outcome_obj_, namespace_type_;
  std::unique_ptr<curio::python::RoundArrays> arrays_;
  curio::PolicyTraits traits_;
  std::string where_ = "?", class_name_ = "?";
};

}  // namespace

CURIO_REGISTER_POLICY(PythonPolicy, "python", "1.0.0",
                      "a question policy written as a Python class (params: file, class)")
