// The plugin `python`: an optimizer written in Python, run in its trial's worker like any C++
// plugin (docs/plugins.md, "A Python optimizer in ten minutes"). The experiment names a script and
// a class; the class implements one of two protocols:
//
//   optimize(objective, budget, rng[, task]) -> params     one call per window
//   start(dim, budget, rng); ask() -> points; tell(points, values)[; answer() -> params]
//
// plus an optional fit(training) for learning methods. `objective` is the trial's objective as a
// batch callable (eqbench/python/objective.hpp), `rng` a numpy Generator seeded from the window's
// stream (which also seeds Python's `random`, numpy's global generator and, when the script has
// imported it, torch), `task` the window (Task below). Every guarantee of a C++ plugin holds: the
// objective counts the budget; the seeds come from the cell identity; a Python exception is a
// failed optimization whose reason is the traceback's last line (the whole traceback goes to the
// worker's log); a crash, the timeout and the memory limit end the worker as for any plugin; the
// script's SHA-256 is recorded with every trial (OptionType::kFile).
#include <dlfcn.h>

#include <pybind11/embed.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <limits>
#include <memory>
#include <mutex>
#include <span>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "eqbench/python/arrays.hpp"
#include "eqbench/python/objective.hpp"
#include "eqbench/sdk/fields.hpp"
#include "eqbench/sdk/plugin.hpp"

namespace eqbench::python_plugin {

namespace py = pybind11;
using python::ObjectiveHandle;

struct PythonConfig {
  std::string script;  // the path the host resolved
  std::string class_name;
  std::string args = "{}";
};

const sdk::FieldTable<PythonConfig>& Fields() {
  using C = PythonConfig;
  static const auto fields =
      sdk::FieldTable<C>()
          .File(&C::script, "script", "the Python file that defines the optimizer class")
          .RequiredString(&C::class_name, "class", "the optimizer class in the script")
          .String(&C::args, "args", {}, sdk::OptionOrigin::kOurs,
                  "keyword arguments of the class's constructor, a JSON object ('{\"batch\": 20}')");
  return fields;
}

sdk::OptionsSchema Schema() { return Fields().Schema(); }

// A window as a Python optimizer sees it (the arrays are copies: they outlive the window).
struct Task {
  py::array_t<float> window;  // the raw received window, volts
  py::array_t<float> input;   // the transmitted window at the same samples, volts
  py::array_t<float> state;   // the harness's state [latent mean, latent spread]; empty without a latent model
  double dt_ps = 0.0;
  double ui_ps = 0.0;
  py::object objective;  // an Objective, valid during the call that received the task
};

// A learning method's training units as Python sees them (valid during fit).
class TrainingSet {
 public:
  TrainingSet(sdk::TrainingSet& training, sdk::Progress& progress, py::object rng)
      : training_(&training), progress_(&progress), rng_(std::move(rng)) {}

  std::size_t units() const { return Get().units(); }
  std::size_t windows() const { return Get().windows(); }
  std::size_t validation_windows() const { return Get().validation_windows(); }
  py::object rng() const { return rng_; }
  // A task on a training window drawn with the fit stream, or validation window `index`; the
  // previous task's objective expires (the harness keeps one training task at a time).
  py::object SampleTask();
  py::object ValidationTask(std::size_t index);
  void Report(double fraction, const std::string& message) { Progress().Report(fraction, message); }
  void Record(const std::string& metric, std::int64_t step, double value) { Progress().Record(metric, step, value); }
  // Ends the set's life: fit has returned.
  void Expire();

 private:
  sdk::TrainingSet& Get() const {
    if (training_ == nullptr) throw std::runtime_error("the training set is only valid during fit");
    return *training_;
  }
  sdk::Progress& Progress() const {
    if (progress_ == nullptr) throw std::runtime_error("the training set is only valid during fit");
    return *progress_;
  }

  sdk::TrainingSet* training_;
  sdk::Progress* progress_;
  py::object rng_;
  py::object last_objective_;
};

namespace {

// The module the plugin's Python types live in (made in place: the interpreter may have started
// before this library was loaded, when the host process embeds Python itself).
py::module_ TrialModule() {
  py::module_ module = py::reinterpret_borrow<py::module_>(PyImport_AddModule("_eqbench_trial"));
  if (py::hasattr(module, "Task")) return module;
  python::BindObjective(module);
  py::class_<Task>(module, "Task",
                   "One window of a trial: the raw window, the transmitted input, the state, the objective")
      .def_readonly("window", &Task::window)
      .def_readonly("input", &Task::input)
      .def_readonly("state", &Task::state)
      .def_readonly("dt_ps", &Task::dt_ps)
      .def_readonly("ui_ps", &Task::ui_ps)
      .def_readonly("objective", &Task::objective);
  py::class_<TrainingSet>(module, "TrainingSet", "The training units of a trial, for fit (valid during fit)")
      .def_property_readonly("units", &TrainingSet::units, "how many training units tasks are drawn from")
      .def_property_readonly("rng", &TrainingSet::rng, "the fit stream: a numpy Generator, the only randomness of fit")
      .def_property_readonly("windows", &TrainingSet::windows,
                             "how many distinct training windows sample_task draws from")
      .def_property_readonly(
          "validation_windows", &TrainingSet::validation_windows,
          "how many validation windows (early stopping), disjoint from every training and scored window")
      .def("sample_task", &TrainingSet::SampleTask,
           "A task on a random training window (the previous task's objective expires)")
      .def("validation_task", &TrainingSet::ValidationTask, py::arg("index"),
           "Validation window `index` (0 <= index < validation_windows) as a task, the same window for the same\n"
           "index (the previous task's objective expires); IndexError outside the range")
      .def("report", &TrainingSet::Report, py::arg("fraction"), py::arg("message"),
           "Progress of the fit, in [0, 1], for the worker's log")
      .def("record", &TrainingSet::Record, py::arg("metric"), py::arg("step"), py::arg("value"),
           "A point of a training curve, stored with the trial");
  return module;
}

// Starts the interpreter once per process (the worker's), unless the host already has one.
void EnsurePython() {
  static std::once_flag once;
  std::call_once(once, [] {
    // One thread per trial, as the harness gives every plugin (provenance threads_per_worker).
    for (const char* variable : {"OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"})
      setenv(variable, "1", 0);
    // This library, loaded with RTLD_LOCAL, brought libpython; the extension modules Python loads
    // (numpy's) expect its symbols to be global.
    Dl_info info{};
    if (dladdr(reinterpret_cast<void*>(&Py_IsInitialized), &info) != 0 && info.dli_fname != nullptr)
      dlopen(info.dli_fname, RTLD_NOW | RTLD_GLOBAL | RTLD_NOLOAD);
    if (Py_IsInitialized()) return;
    py::initialize_interpreter(/*init_signal_handlers=*/false);  // the worker's signals stay its own
    {
      // Output reaches the worker's log line by line: the worker ends with _exit, flushing nothing.
      py::module_ sys = py::module_::import("sys");
      for (const char* stream : {"stdout", "stderr"})
        sys.attr(stream).attr("reconfigure")(py::arg("line_buffering") = true);
      // The eqbench package of the build tree (build/plugins/../python), for scripts that use it.
      Dl_info self{};
      if (dladdr(reinterpret_cast<void*>(&EnsurePython), &self) != 0 && self.dli_fname != nullptr) {
        const std::filesystem::path package =
            std::filesystem::path(self.dli_fname).parent_path().parent_path() / "python";
        std::error_code ignored;
        if (std::filesystem::is_directory(package / "eqbench", ignored))
          sys.attr("path").attr("append")(package.string());
      }
    }
    PyEval_SaveThread();  // every entry below takes the GIL for itself
  });
}

// The message of a Python exception: its traceback's last line ("ZeroDivisionError: division by
// zero"), after printing the whole traceback to the worker's log.
std::string PythonFailure(py::error_already_set& error) {
  try {
    py::module_ traceback = py::module_::import("traceback");
    // The exception alone (Python 3.10+), with its trace when it has one (none when it was raised
    // before a Python frame ran, e.g. by a call with wrong arguments).
    if (error.trace()) PyException_SetTraceback(error.value().ptr(), error.trace().ptr());
    const py::list lines = traceback.attr("format_exception")(error.value());
    std::string text;
    for (const py::handle line : lines) text += line.cast<std::string>();
    py::module_::import("sys").attr("stderr").attr("write")(text);
    std::string last = text;
    while (!last.empty() && last.back() == '\n') last.pop_back();
    const std::size_t newline = last.rfind('\n');
    return newline == std::string::npos ? last : last.substr(newline + 1);
  } catch (const py::error_already_set&) {
    return error.what();
  }
}

// Runs `call` with the GIL held; a Python exception becomes std::runtime_error with its last line.
template <typename F>
auto WithPython(F&& call) {
  py::gil_scoped_acquire gil;
  try {
    return call();
  } catch (py::error_already_set& error) {
    throw std::runtime_error(PythonFailure(error));
  }
}

// A numpy Generator on `seed`; Python's random, numpy's global generator and (when loaded) torch
// are seeded from it too, so that a script that uses them anyway stays reproducible.
py::object SeededGenerator(std::uint64_t seed) {
  py::module_ numpy = py::module_::import("numpy");
  py::module_::import("random").attr("seed")(seed);
  numpy.attr("random").attr("seed")(seed % (std::uint64_t{1} << 32));
  py::dict modules = py::module_::import("sys").attr("modules");
  if (modules.contains("torch")) modules["torch"].attr("manual_seed")(seed % (std::uint64_t{1} << 63));
  return numpy.attr("random").attr("default_rng")(seed);
}

py::array_t<float> Copy(std::span<const float> values) {
  return py::array_t<float>(static_cast<py::ssize_t>(values.size()), values.data());
}

// The Python Task of `task`; its objective handle is `objective`.
py::object MakeTask(const sdk::Task& task, py::object objective) {
  return py::cast(
      Task{Copy(task.window_v), Copy(task.input_v), Copy(task.state), task.dt_ps, task.ui_ps, std::move(objective)});
}

py::object Handle(sdk::Objective& objective) { return py::cast(ObjectiveHandle(objective, nullptr)); }
void Expire(py::object& handle) {
  if (handle) handle.cast<ObjectiveHandle&>().Expire();
}

// The answer `params` as d doubles (what the harness checks: the length, NaN, the box).
std::vector<double> Params(const py::handle& params) {
  py::module_ numpy = py::module_::import("numpy");
  py::array_t<double> flat = numpy.attr("asarray")(params, py::arg("dtype") = "float64").attr("reshape")(-1);
  return std::vector<double>(flat.data(), flat.data() + flat.size());
}

}  // namespace

py::object TrainingSet::SampleTask() {
  python_plugin::Expire(last_objective_);
  sdk::Task& task = Get().SampleTask(Get().rng());
  last_objective_ = Handle(task.objective);
  return MakeTask(task, last_objective_);
}

py::object TrainingSet::ValidationTask(std::size_t index) {
  const std::size_t count = Get().validation_windows();
  if (index >= count)
    throw py::index_error("validation_task(" + std::to_string(index) + "): the training set has " +
                          std::to_string(count) + " validation windows");
  python_plugin::Expire(last_objective_);
  sdk::Task& task = Get().ValidationTask(index, Get().rng());
  last_objective_ = Handle(task.objective);
  return MakeTask(task, last_objective_);
}

void TrainingSet::Expire() {
  python_plugin::Expire(last_objective_);
  training_ = nullptr;
  progress_ = nullptr;
}

class PythonOptimizer final : public sdk::Optimizer {
 public:
  explicit PythonOptimizer(const sdk::Options& options) {
    EnsurePython();
    WithPython([&] {
      TrialModule();
      const PythonConfig config = Fields().Read(options);
      const std::string& script = config.script;
      const std::string& class_name = config.class_name;
      py::module_ importlib = py::module_::import("importlib.util");
      py::module_ sys = py::module_::import("sys");
      // The script's folder first on the path: it may import its helpers.
      sys.attr("path").attr("insert")(0, std::filesystem::path(script).parent_path().string());
      const std::string module_name = "eqbench_script_" + std::filesystem::path(script).stem().string();
      py::object spec = importlib.attr("spec_from_file_location")(module_name, script);
      if (spec.is_none()) throw std::invalid_argument("python: " + script + " is not a Python file");
      py::object module = importlib.attr("module_from_spec")(spec);
      sys.attr("modules")[py::str(module_name)] = module;
      spec.attr("loader").attr("exec_module")(module);
      if (!py::hasattr(module, class_name.c_str()))
        throw std::invalid_argument("python: " + script + " defines no class '" + class_name + "'");
      py::object kwargs = py::module_::import("json").attr("loads")(config.args);
      if (!py::isinstance<py::dict>(kwargs)) throw std::invalid_argument("python: option 'args' is not a JSON object");
      py::object instance = module.attr(class_name.c_str())(**kwargs);
      ask_tell_ = !py::hasattr(instance, "optimize");
      if (ask_tell_ &&
          !(py::hasattr(instance, "start") && py::hasattr(instance, "ask") && py::hasattr(instance, "tell")))
        throw std::invalid_argument("python: class '" + class_name +
                                    "' has neither optimize(objective, budget, rng) "
                                    "nor start(dim, budget, rng), ask() and tell(points, values)");
      takes_task_ = !ask_tell_ && py::module_::import("inspect")
                                      .attr("signature")(instance.attr("optimize"))
                                      .attr("parameters")
                                      .contains("task");
      label_ = class_name;
      instance_ = std::move(instance);  // last: nothing throws after it (it must not die without the GIL)
    });
  }

  ~PythonOptimizer() override {
    py::gil_scoped_acquire gil;
    instance_ = py::object();
  }

  void Fit(sdk::TrainingSet& training, sdk::Progress& progress) override {
    WithPython([&] {
      if (!py::hasattr(instance_, "fit")) return;
      py::object set = py::cast(TrainingSet(training, progress, SeededGenerator(training.rng().engine()())));
      try {
        instance_.attr("fit")(set);
      } catch (...) {
        set.cast<TrainingSet&>().Expire();
        throw;
      }
      set.cast<TrainingSet&>().Expire();
    });
  }

  sdk::OptimizeResult Optimize(sdk::Task& task) override {
    return WithPython([&] {
      py::object objective = Handle(task.objective);
      try {
        sdk::OptimizeResult result = ask_tell_ ? AskTell(task, objective) : OptimizeCall(task, objective);
        Expire(objective);
        return result;
      } catch (...) {
        Expire(objective);
        throw;
      }
    });
  }

 private:
  sdk::OptimizeResult OptimizeCall(sdk::Task& task, const py::object& objective) {
    const std::size_t budget = task.objective.budget();
    py::object rng = SeededGenerator(task.rng.engine()());
    py::object answer =
        takes_task_ ? instance_.attr("optimize")(objective, budget, rng, py::arg("task") = MakeTask(task, objective))
                    : instance_.attr("optimize")(objective, budget, rng);
    return Answer(Params(answer), task.objective, label_ + ".optimize");
  }

  // The ask/tell loop: until the budget is spent or ask() has no more points; the answer is
  // answer() when the class has it, else the best point told.
  sdk::OptimizeResult AskTell(sdk::Task& task, const py::object& objective) {
    const std::size_t dim = task.objective.dim();
    instance_.attr("start")(dim, task.objective.budget(), SeededGenerator(task.rng.engine()()));
    sdk::BestPoint best(dim);
    bool asked_nothing = false;
    while (!task.objective.budget_spent()) {
      py::object asked = instance_.attr("ask")();
      if (!asked.is_none()) asked = py::module_::import("numpy").attr("asarray")(asked, py::arg("dtype") = "float64");
      if (asked.is_none() || py::array(asked).size() == 0) {
        asked_nothing = true;
        break;
      }
      const python::ArrayView<double> points = python::PointsView(asked, dim, "the points ask() returned");
      py::array_t<double> values = objective(points.array);
      const std::size_t evaluated = static_cast<std::size_t>(values.size());
      best.Update(points.values(), {values.data(), evaluated}, evaluated);
      instance_.attr("tell")(points.array[py::slice(0, static_cast<py::ssize_t>(evaluated), 1)], values);
    }
    if (py::hasattr(instance_, "answer"))
      return Answer(Params(instance_.attr("answer")()), task.objective, label_ + ".answer");
    sdk::OptimizeResult result = best.Answer(asked_nothing ? sdk::Status::kConverged : sdk::Status::kBudgetSpent,
                                             "best point told to " + label_);
    return result;
  }

  static sdk::OptimizeResult Answer(std::vector<double> params, const sdk::Objective& objective,
                                    const std::string& by) {
    return {.params = std::move(params),
            .status = objective.budget_spent() ? sdk::Status::kBudgetSpent : sdk::Status::kConverged,
            .evaluations = 0,
            .message = "answered by " + by + " after " + std::to_string(objective.evaluations()) + " evaluations"};
  }

  py::object instance_;
  bool ask_tell_ = false;
  bool takes_task_ = false;
  std::string label_;
};

}  // namespace eqbench::python_plugin

EQBENCH_PLUGIN(eqbench::python_plugin::PythonOptimizer, "python", "1.0.0",
               "A Python optimizer: a class in a script, with optimize(objective, budget, rng) or ask/tell",
               eqbench::python_plugin::Schema)
