// eqbench._core: the C++ half of the `eqbench` Python package (docs/python.md). It uses what the
// CLI uses: the true eye, the equalizers, dataset folders and the generator, the harness's window
// objective and latent state, the learning plugins' window features. Waveforms come in and go out
// as numpy arrays without copies where the layout allows; the GIL is released around every piece
// of C++ work; bad input is a ValueError or TypeError with a one-line message, never a crash.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>
#include <pybind11/stl/filesystem.h>

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <limits>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <tuple>
#include <vector>

#include "eqbench/datasets/dataset.hpp"
#include "eqbench/datasets/input_error.hpp"
#include "eqbench/datasets/labels.hpp"
#include "eqbench/equalizers/equalizer.hpp"
#include "eqbench/equalizers/window_equalizer.hpp"
#include "eqbench/eye/eye.hpp"
#include "eqbench/eye/eye_labeler.hpp"
#include "eqbench/latent/latent_model.hpp"
#include "eqbench/python/arrays.hpp"
#include "eqbench/python/objective.hpp"
#include "eqbench/rl_common/training.hpp"
#include "eqbench/runner/eye_objective.hpp"
#include "eqbench/runner/latent_objective.hpp"
#include "eqbench/runner/window_objectives.hpp"

namespace eqbench::python {
namespace {

namespace fs = std::filesystem;

// The objective of Dataset.objective without a budget: as good as unlimited.
constexpr std::size_t kUnlimitedBudget = std::size_t{1} << 62;

eye::EyeOptions EyeOptionsFrom(double dt_ps, double ui_ps, double resolution_ps, std::optional<double> vref_mv) {
  eye::EyeOptions options;
  options.dt_ps = dt_ps;
  options.ui_ps = ui_ps;
  options.resolution_ps = resolution_ps;
  if (vref_mv) options.vref_v = *vref_mv * 1e-3;
  std::string error;
  if (!options.IsValid(&error)) throw py::value_error(error);
  return options;
}

// The analyzer of this thread for `options`: its buffers are sized once per window length, so a
// loop of eye() calls allocates nothing (as BM_EyeAnalyze's analyzer). One per thread: the GIL is
// released while it runs.
eye::EyeAnalyzer& AnalyzerFor(const eye::EyeOptions& options) {
  using Key = std::tuple<double, double, double, double, double, double, bool>;
  thread_local std::map<Key, eye::EyeAnalyzer> analyzers;
  const Key key{options.dt_ps,
                options.ui_ps,
                options.resolution_ps,
                options.vref_v.value_or(0.0),
                options.mask_width_ps,
                options.mask_half_height_v,
                options.vref_v.has_value()};
  auto it = analyzers.find(key);
  if (it == analyzers.end()) it = analyzers.emplace(key, eye::EyeAnalyzer(options)).first;
  return it->second;
}

eye::EyeResult Eye(const py::handle& waveform, double dt_ps, double ui_ps, double resolution_ps,
                   std::optional<double> vref_mv) {
  const ArrayView<float> samples = WaveformView(waveform);
  eye::EyeAnalyzer& analyzer = AnalyzerFor(EyeOptionsFrom(dt_ps, ui_ps, resolution_ps, vref_mv));
  py::gil_scoped_release released;
  return analyzer.Analyze(samples.values());
}

// The equalized waveform, written into `out` (float32, the waveform's length) or a new array.
// mode "physical" equalizes as the harness does (DFE-4's decision timing from the raw window).
py::array_t<float> Equalize(const py::handle& waveform, const std::string& eq, const py::handle& params, double dt_ps,
                            double ui_ps, const std::string& mode, const py::object& out) {
  const ArrayView<float> samples = WaveformView(waveform);
  if (mode != "physical" && mode != "paper")
    throw py::value_error("mode: unknown DFE mode '" + mode + "' (known: physical, paper)");
  eye::EyeOptions timing;
  timing.dt_ps = dt_ps;
  timing.ui_ps = ui_ps;
  std::unique_ptr<equalizers::Equalizer> paper;
  std::unique_ptr<equalizers::WindowEqualizer> harness;
  if (mode == "paper") {
    equalizers::DfeOptions dfe = equalizers::DfeOptionsFor(timing);
    dfe.mode = equalizers::DfeMode::kPaper;
    paper = equalizers::MakeEqualizer(eq, dfe, equalizers::CtleOptionsFor(timing));
  } else {
    harness = std::make_unique<equalizers::WindowEqualizer>(samples.values(), eq, timing);
  }
  const std::size_t dim = static_cast<std::size_t>(paper ? paper->num_params() : harness->num_params());
  const ArrayView<double> point = PointsView(params, dim, "params");
  if (PointCount(point, dim) != 1)
    throw py::value_error("params must be one point of " + std::to_string(dim) + " values");
  py::array_t<float> result;
  if (out.is_none()) {
    result = py::array_t<float>(static_cast<py::ssize_t>(samples.values().size()));
  } else {
    if (!py::isinstance<py::array_t<float>>(out) || py::array(out).ndim() != 1 ||
        !(py::array(out).flags() & py::array::c_style) || !py::array(out).writeable())
      throw py::type_error("out must be a writable, contiguous 1-D float32 numpy array");
    result = py::reinterpret_borrow<py::array_t<float>>(out);
    if (static_cast<std::size_t>(result.size()) != samples.values().size())
      throw py::value_error("out has " + std::to_string(result.size()) + " samples, the waveform " +
                            std::to_string(samples.values().size()));
  }
  const std::span<float> into(result.mutable_data(), static_cast<std::size_t>(result.size()));
  {
    py::gil_scoped_release released;
    if (paper) {
      paper->Apply(samples.values(), point.values(), into);
    } else {
      const std::span<const float> equalized = harness->Apply(point.values());
      std::copy(equalized.begin(), equalized.end(), into.begin());
    }
  }
  return result;
}

std::vector<std::string> ParamNames(const std::string& eq) { return equalizers::MakeEqualizer(eq)->param_names(); }

// A loaded dataset folder, shared by the arrays and objectives made from it.
struct PyDataset {
  std::shared_ptr<const Dataset> dataset;

  const Dataset& get() const { return *dataset; }
  WindowSpec Windows(std::size_t length, std::size_t stride, std::size_t count) const {
    WindowSpec spec{.length = length, .stride = stride, .count = count};
    std::string error;
    if (!spec.IsValid(&error)) throw py::value_error(error);
    return spec;
  }
};

PyDataset LoadDataset(const fs::path& path) {
  py::gil_scoped_release released;  // reads and checks every record
  return {std::make_shared<const Dataset>(Dataset::Load(path))};
}

PyDataset Generate(const fs::path& out, const std::string& preset, int units, int shifted_units,
                   std::size_t samples_per_unit, std::uint64_t seed, const std::optional<fs::path>& channel) {
  GeneratorConfig config;
  config.preset = preset;
  config.units = units;
  config.shifted_units = shifted_units;
  config.samples_per_unit = samples_per_unit;
  config.seed = seed;
  if (channel) {  // every unit on the one file, as `data generate --channel FILE --units-per-channel N`
    config.channel_files = {*channel};
    config.units_per_channel = units;
  }
  eye::EyeOptions timing;
  timing.dt_ps = config.dt_ps;
  timing.ui_ps = config.ui_ps;
  config.mask_margin_probe = eye::MakeMaskMarginProbe(timing);
  std::string error;
  if (!config.IsValid(&error)) throw py::value_error(error);
  {
    py::gil_scoped_release released;
    WriteSyntheticDataset(out, config);
  }
  return LoadDataset(out);
}

// Window offsets as a numpy int64 array.
py::array_t<std::int64_t> OffsetArray(const std::vector<std::size_t>& offsets) {
  py::array_t<std::int64_t> array(static_cast<py::ssize_t>(offsets.size()));
  std::copy(offsets.begin(), offsets.end(), array.mutable_data());
  return array;
}

py::dict UnitInfoDict(const UnitInfo& unit) {
  py::dict info;
  info["unit"] = unit.unit;
  info["corner"] = unit.corner;
  info["channel_source"] = unit.channel_source;
  info["samples"] = unit.samples;
  info["tx_swing_v"] =
      unit.tx_swing_v ? py::object(py::float_(*unit.tx_swing_v)) : py::object(py::none());  // none: a capture
  return info;
}

// The raw windows' labels (mask verdict, raw area) of one unit, cached in the dataset folder.
py::dict Labels(const PyDataset& self, int unit, std::size_t length, std::size_t stride, std::size_t count) {
  const WindowSpec spec = self.Windows(length, stride, count);
  const DatasetManifest& m = self.get().manifest();
  eye::EyeOptions timing;
  timing.dt_ps = m.dt_ps;
  timing.ui_ps = m.ui_ps;
  UnitLabels labels;
  {
    py::gil_scoped_release released;
    labels = LabelUnit(self.get(), unit, spec, eye::MakeEyeLabeler(timing));
  }
  py::dict out;
  out["offsets"] = OffsetArray(labels.offsets);
  out["raw_area_mv_ps"] =
      py::array_t<float>(static_cast<py::ssize_t>(labels.raw_area_mv_ps.size()), labels.raw_area_mv_ps.data());
  py::array_t<bool> valid(static_cast<py::ssize_t>(labels.valid.size()));
  for (std::size_t i = 0; i < labels.valid.size(); ++i) valid.mutable_data()[i] = labels.valid[i] != 0;
  out["valid"] = valid;
  return out;
}

// The windows of one segment of a unit's record ([segments], docs/experiments.md), placed as the
// harness places them: "training" and "validation" `count` windows spread evenly over the segment
// (a learning method's training and validation windows), "scored" the [windows] spec (length,
// stride, count) from the segment's start (every method's scored windows).
py::array_t<std::int64_t> SegmentWindows(const PyDataset& self, int unit, const std::string& segment, double train,
                                         double validation, std::size_t count, std::size_t length, std::size_t stride) {
  const RecordSegments segments{.train = train, .validation = validation};
  std::string error;
  if (!segments.IsValid(&error)) throw py::value_error(error);
  const std::size_t samples = self.get().d_o(unit).size();
  if (segment == "scored") return OffsetArray(OffsetsIn(self.Windows(length, stride, count), segments.Scored(samples)));
  if (segment != "training" && segment != "validation")
    throw py::value_error("segment: unknown segment '" + segment + "' (training, validation, scored)");
  if (count == 0) throw py::value_error("count: at least 1 " + segment + " window");
  const RecordSegments::Range range = segment == "training" ? segments.Training(samples) : segments.Validation(samples);
  const std::vector<std::size_t> offsets = EvenlySpacedOffsets(range, length, count);
  if (offsets.size() < count)
    throw py::value_error("unit " + std::to_string(unit) + ": the " + segment + " segment (samples " +
                          std::to_string(range.begin) + ".." + std::to_string(range.end) + ") holds " +
                          std::to_string(offsets.size()) + " distinct windows of " + std::to_string(length) +
                          " samples, fewer than the " + std::to_string(count) + " asked for");
  return OffsetArray(offsets);
}

// The harness's eye objective of one window (runner::EyeObjective, what a trial's optimizer gets).
struct DatasetObjective {
  std::shared_ptr<const Dataset> dataset;  // the window is a view of its record
  std::unique_ptr<runner::EyeObjective> objective;
};

ObjectiveHandle MakeObjective(const PyDataset& self, int unit, std::size_t offset, const std::string& eq,
                              std::optional<std::size_t> budget, std::size_t length) {
  if (budget && *budget == 0) throw py::value_error("budget must be at least 1 evaluation");
  const std::span<const float> window = self.get().Window(unit, offset, length);
  auto owner = std::make_shared<DatasetObjective>();
  owner->dataset = self.dataset;
  owner->objective = std::make_unique<runner::EyeObjective>(window, eq, runner::EyeOptionsOf(self.get()),
                                                            budget.value_or(kUnlimitedBudget));
  sdk::Objective& objective = *owner->objective;
  return ObjectiveHandle(objective, std::move(owner));
}

// A latent model as the source of a window's state [latent mean, latent spread]: the statistics
// the harness gives a learning method (runner::ComputeLatentState), under the model's own options.
struct PyLatentModel {
  std::unique_ptr<runner::LatentEvaluator> evaluator;
};

PyLatentModel LoadLatentModel(const fs::path& path, std::optional<std::size_t> window_length,
                              const std::optional<PyDataset>& dataset, std::size_t mc_samples) {
  latent::ModelExpectations expected;
  expected.input_length = window_length;
  if (dataset) expected.dataset_checksum = dataset->get().manifest().Checksum();
  runner::LatentObjectiveOptions options;
  options.mc_samples = mc_samples;
  py::gil_scoped_release released;  // loads LibTorch on first use
  return {std::make_unique<runner::LatentEvaluator>(latent::LatentModel::Load(path, expected), options)};
}

py::array_t<float> LatentState(const PyLatentModel& self, const py::handle& window, std::uint64_t mask_seed) {
  const ArrayView<float> samples = WaveformView(window, "the window");
  runner::LatentState state;
  {
    py::gil_scoped_release released;
    state = runner::ComputeLatentState(*self.evaluator, samples.values(), mask_seed);
  }
  return py::array_t<float>(static_cast<py::ssize_t>(state.values.size()), state.values.data());
}

py::array_t<float> WindowFeatures(const py::handle& window, double dt_ps, double ui_ps) {
  const ArrayView<float> samples = WaveformView(window, "the window");
  if (!(dt_ps > 0.0) || !(ui_ps > 0.0)) throw py::value_error("dt_ps and ui_ps must be positive");
  std::vector<float> features;
  {
    py::gil_scoped_release released;
    features = rl::WindowFeatures(samples.values(), dt_ps, ui_ps);
  }
  return py::array_t<float>(static_cast<py::ssize_t>(features.size()), features.data());
}

py::dict EyeDict(const eye::EyeResult& r) {
  py::dict d;
  d["window_area_mv_ps"] = r.window_area_mv_ps;
  d["mask_pass"] = r.mask_pass;
  d["eye_height_mv"] = r.eye_height_mv;
  d["eye_width_ps"] = r.eye_width_ps;
  d["vref_mv"] = r.vref_mv;
  d["center_ps"] = r.center_ps;
  d["center_mv"] = r.center_mv;
  d["n_columns"] = r.n_columns;
  d["run_start"] = r.run_start;
  d["run_length"] = r.run_length;
  d["center_column"] = r.center_column;
  return d;
}

}  // namespace
}  // namespace eqbench::python

PYBIND11_MODULE(_core, m) {
  using namespace eqbench;
  using namespace eqbench::python;
  m.doc() = "eqbench's C++ core: the true eye, the equalizers, datasets and the harness's objective (docs/python.md)";

  // A file, flag or value a user can fix: ValueError with eqbench's one-line message.
  py::register_exception_translator([](std::exception_ptr error) {
    try {
      if (error) std::rethrow_exception(error);
    } catch (const InputError& e) {
      PyErr_SetString(PyExc_ValueError, e.what());
    }
  });

  BindObjective(m);

  py::class_<eye::EyeResult>(m, "EyeResult", "The true eye of a window: the fields of `eqbench eye --json`")
      .def_readonly("window_area_mv_ps", &eye::EyeResult::window_area_mv_ps)
      .def_readonly("mask_pass", &eye::EyeResult::mask_pass)
      .def_readonly("eye_height_mv", &eye::EyeResult::eye_height_mv)
      .def_readonly("eye_width_ps", &eye::EyeResult::eye_width_ps)
      .def_readonly("vref_mv", &eye::EyeResult::vref_mv)
      .def_readonly("center_ps", &eye::EyeResult::center_ps)
      .def_readonly("center_mv", &eye::EyeResult::center_mv)
      .def_readonly("n_columns", &eye::EyeResult::n_columns)
      .def_readonly("run_start", &eye::EyeResult::run_start)
      .def_readonly("run_length", &eye::EyeResult::run_length)
      .def_readonly("center_column", &eye::EyeResult::center_column)
      .def_readonly("mask_margin_mv", &eye::EyeResult::mask_margin_mv)
      .def("to_dict", &EyeDict, "The fields of `eqbench eye --json` as a dict")
      .def("__repr__", [](const eye::EyeResult& r) {
        return "<EyeResult window_area_mv_ps=" + std::to_string(r.window_area_mv_ps) +
               " mask_pass=" + (r.mask_pass ? "True" : "False") + ">";
      });

  m.def("eye", &Eye, py::arg("waveform"), py::kw_only(), py::arg("dt_ps") = kDefaultDtPs, py::arg("ui_ps") = kDdr5UiPs,
        py::arg("resolution_ps") = 1.0, py::arg("vref_mv") = py::none(),
        "The true eye of a waveform (volts; a 1-D float32 array is read in place, float64 is rounded\n"
        "to float32): window area, mask verdict, height, width, threshold and centre (docs/physics.md).");
  m.def("equalize", &Equalize, py::arg("waveform"), py::arg("eq"), py::arg("params"), py::kw_only(),
        py::arg("dt_ps") = kDefaultDtPs, py::arg("ui_ps") = kDdr5UiPs, py::arg("mode") = "physical",
        py::arg("out") = py::none(),
        "The waveform equalized by `eq` ('dfe4' or 'ctle-dfe4') with normalized parameters in [0, 1]\n"
        "(mode 'physical', as the harness; 'paper': the paper's literal sample-spaced DFE). Writes into\n"
        "`out` (a float32 array of the waveform's length) when given, else into a new array.");
  m.def("param_names", &ParamNames, py::arg("eq"), "The parameter names of an equalizer, in order");
  m.def("improvement_percent", &eye::ImprovementPercent, py::arg("raw_area_mv_ps"), py::arg("equalized_area_mv_ps"),
        "100 (A_eq - A_raw) / A_raw, or None when the raw area is below the floor (as the tables)");
  m.attr("MIN_RAW_AREA_MV_PS") = eye::kMinRawAreaMvPs;
  m.def("window_features", &WindowFeatures, py::arg("window"), py::kw_only(), py::arg("dt_ps") = kDefaultDtPs,
        py::arg("ui_ps") = kDdr5UiPs,
        "The 22 window features a learning plugin observes when a trial has no latent model");

  py::class_<PyDataset>(m, "Dataset",
                        "A dataset folder (units of d_i/d_o records, docs/datasets.md), loaded and checked")
      .def(py::init(&LoadDataset), py::arg("path"))
      .def_property_readonly("path", [](const PyDataset& d) { return d.get().dir(); })
      .def_property_readonly("checksum", [](const PyDataset& d) { return d.get().manifest().Checksum(); })
      .def_property_readonly("preset", [](const PyDataset& d) { return d.get().manifest().preset; })
      .def_property_readonly("seed", [](const PyDataset& d) { return d.get().manifest().seed; })
      .def_property_readonly("dt_ps", [](const PyDataset& d) { return d.get().manifest().dt_ps; })
      .def_property_readonly("ui_ps", [](const PyDataset& d) { return d.get().manifest().ui_ps; })
      .def_property_readonly(
          "units",
          [](const PyDataset& d) {
            std::vector<int> units;
            for (const UnitInfo& u : d.get().manifest().units) units.push_back(u.unit);
            return units;
          },
          "the 1-based unit numbers")
      .def(
          "unit_info", [](const PyDataset& d, int unit) { return UnitInfoDict(d.get().unit_info(unit)); },
          py::arg("unit"))
      .def(
          "d_o",
          [](const py::object& self, int unit) {
            return ReadOnlyView(self.cast<const PyDataset&>().get().d_o(unit), self);
          },
          py::arg("unit"), "the received record of a unit (read-only float32 view, volts)")
      .def(
          "d_i",
          [](const py::object& self, int unit) {
            return ReadOnlyView(self.cast<const PyDataset&>().get().d_i(unit), self);
          },
          py::arg("unit"),
          "the transmitted record of a unit (read-only float32 view, volts; empty for a capture without d_i)")
      .def(
          "window",
          [](const py::object& self, int unit, std::size_t offset, std::size_t length) {
            return ReadOnlyView(self.cast<const PyDataset&>().get().Window(unit, offset, length), self);
          },
          py::arg("unit"), py::arg("offset"), py::arg("length") = kWindowSamples,
          "the raw window of d_o at `offset` (a read-only view)")
      .def(
          "input_window",
          [](const py::object& self, int unit, std::size_t offset, std::size_t length) {
            const Dataset& d = self.cast<const PyDataset&>().get();
            d.Window(unit, offset, length);  // the same checks as the received window
            return ReadOnlyView(d.InputWindow(unit, offset, length), self);
          },
          py::arg("unit"), py::arg("offset"), py::arg("length") = kWindowSamples,
          "the transmitted window of d_i at the same samples (a read-only view; empty for a capture without d_i)")
      .def(
          "offsets",
          [](const PyDataset& d, int unit, std::size_t length, std::size_t stride, std::size_t count) {
            return OffsetArray(d.Windows(length, stride, count).Offsets(d.get().d_o(unit).size()));
          },
          py::arg("unit"), py::kw_only(), py::arg("length") = kWindowSamples, py::arg("stride") = kWindowSamples,
          py::arg("count") = 0, "the window offsets of a unit on a stride grid (count 0: every window that fits)")
      .def("segment_windows", &SegmentWindows, py::arg("unit"), py::arg("segment"), py::kw_only(), py::arg("train"),
           py::arg("validation"), py::arg("count"), py::arg("length") = kWindowSamples, py::arg("stride") = 1,
           "The offsets of a segment's windows as an experiment's [segments] (train, validation fractions)\n"
           "places them: 'training' or 'validation': `count` windows spread evenly over the segment (the\n"
           "train_windows_per_unit / validation_windows_per_unit of a learning method); 'scored': the\n"
           "[windows] spec (length, stride, count; 0: every window) from the scored segment's start")
      .def("labels", &Labels, py::arg("unit"), py::kw_only(), py::arg("length") = kWindowSamples,
           py::arg("stride") = 1000, py::arg("count") = 0,
           "the raw windows' labels: {'offsets', 'raw_area_mv_ps', 'valid'} (mask verdicts), cached in the folder")
      .def("objective", &MakeObjective, py::arg("unit"), py::arg("offset"), py::arg("eq"), py::kw_only(),
           py::arg("budget") = py::none(), py::arg("length") = kWindowSamples,
           "The harness's true-eye objective of one window: a batch callable counting evaluations\n"
           "against `budget` (None: no practical limit)")
      .def("__len__", [](const PyDataset& d) { return d.get().unit_count(); })
      .def("__repr__", [](const PyDataset& d) {
        return "<eqbench Dataset " + d.get().dir().string() + " (" + std::to_string(d.get().unit_count()) + " units)>";
      });

  m.def("generate", &Generate, py::arg("out"), py::kw_only(), py::arg("preset") = "ddr5-6400", py::arg("units") = 8,
        py::arg("shifted_units") = 0, py::arg("samples_per_unit") = 310000, py::arg("seed") = 1,
        py::arg("channel") = py::none(),
        "Generates a synthetic dataset folder as `eqbench data generate` does and loads it (units 1..units\n"
        "from the nominal population, then shifted_units from the shifted corner)");

  py::class_<PyLatentModel>(m, "LatentModel",
                            "A latent proxy model file (docs/latent.md) as the source of window states")
      .def(py::init(&LoadLatentModel), py::arg("path"), py::kw_only(), py::arg("window_length") = py::none(),
           py::arg("dataset") = py::none(), py::arg("mc_samples") = 100)
      .def("state", &LatentState, py::arg("window"), py::kw_only(), py::arg("mask_seed") = 0,
           "[latent mean, latent spread] of a raw window under M MC-dropout passes (masks from mask_seed)")
      .def_property_readonly("state_size",
                             [](const PyLatentModel& self) { return 2 * self.evaluator->model().latent_dim(); })
      .def_property_readonly("window_length",
                             [](const PyLatentModel& self) { return self.evaluator->model().input_length(); });
}
