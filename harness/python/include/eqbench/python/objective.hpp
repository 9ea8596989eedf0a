// An sdk::Objective as Python sees it: `objective(points)` evaluates a batch of points in [0,1]^d
// and returns their values (to maximize), with the C++ objective's budget rule and counter. The
// `eqbench` module hands these out for a dataset's windows (Dataset.objective) and the Python
// plugin for a trial's windows, so an optimizer written against one runs against the other.
#pragma once

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <cstddef>
#include <memory>
#include <stdexcept>
#include <string>
#include <utility>

#include "eqbench/python/arrays.hpp"
#include "eqbench/sdk/objective.hpp"

namespace eqbench::python {

// The objective behind a Python handle. `owner` keeps alive what the objective refers to (its
// dataset and window); Expire() cuts the handle off when the objective itself goes (a trial's
// window is done, a training set drew its next task), so a handle kept too long raises
// RuntimeError instead of reading freed memory.
class ObjectiveHandle {
 public:
  ObjectiveHandle(sdk::Objective& objective, std::shared_ptr<void> owner)
      : objective_(&objective), owner_(std::move(owner)) {}

  sdk::Objective& get() const {
    if (objective_ == nullptr)
      throw std::runtime_error("this objective belongs to a window that is done (keep no objective past its call)");
    return *objective_;
  }
  void Expire() { objective_ = nullptr; }

 private:
  sdk::Objective* objective_;
  std::shared_ptr<void> owner_;
};

namespace detail {

// Evaluates `points` (a (n, d) or (d,) array); returns the values of the points the budget
// allowed (the first remaining() of them: fewer than n once it runs out, none once it is spent)
// and, when `uncertainty`, their standard deviations (NaN where the evaluator has none).
inline py::object Evaluate(const ObjectiveHandle& handle, const py::handle& points, bool uncertainty) {
  sdk::Objective& objective = handle.get();
  const ArrayView<double> view = PointsView(points, objective.dim());
  const std::size_t n = PointCount(view, objective.dim());
  py::array_t<double> values(static_cast<py::ssize_t>(n));
  py::array_t<double> deviations(static_cast<py::ssize_t>(uncertainty ? n : 0));
  std::size_t evaluated = 0;
  {
    py::gil_scoped_release released;  // the C++ objective needs no Python
    evaluated = objective.Evaluate(view.values(), {values.mutable_data(), n},
                                   uncertainty ? std::span<double>(deviations.mutable_data(), n) : std::span<double>());
  }
  if (evaluated < n) {  // the budget ran out within the batch
    values.resize({static_cast<py::ssize_t>(evaluated)});
    if (uncertainty) deviations.resize({static_cast<py::ssize_t>(evaluated)});
  }
  if (!uncertainty) return values;
  return py::make_tuple(values, deviations);
}

}  // namespace detail

// Registers class `Objective` in `module`. module_local: the module and the plugin each register
// it, and both may live in one interpreter (a plugin's script that imports eqbench).
inline void BindObjective(py::module_& module) {
  py::class_<ObjectiveHandle>(module, "Objective", py::module_local(),
                              "The score to maximize over normalized equalizer parameters in [0, 1]^dim, evaluated\n"
                              "in batches under a budget of evaluations (the C++ objective of the harness).")
      .def("__call__", &detail::Evaluate, py::arg("points"), py::kw_only(), py::arg("uncertainty") = false,
           "Values of a batch of points (an (n, dim) or (dim,) float array in [0, 1]), one per point the\n"
           "budget allows: the first `remaining` of them, so fewer than n once it runs out and none once it is\n"
           "spent. With uncertainty=True, (values, standard deviations), NaN where the evaluator has none.\n"
           "ValueError for a wrong shape or a point outside the box.")
      .def_property_readonly(
          "dim", [](const ObjectiveHandle& h) { return h.get().dim(); }, "parameters per point")
      .def_property_readonly(
          "budget", [](const ObjectiveHandle& h) { return h.get().budget(); }, "evaluations allowed")
      .def_property_readonly(
          "evaluations", [](const ObjectiveHandle& h) { return h.get().evaluations(); }, "evaluations so far")
      .def_property_readonly(
          "remaining", [](const ObjectiveHandle& h) { return h.get().remaining(); }, "evaluations left")
      .def_property_readonly("budget_spent", [](const ObjectiveHandle& h) { return h.get().budget_spent(); })
      .def_property_readonly(
          "has_uncertainty", [](const ObjectiveHandle& h) { return h.get().has_uncertainty(); },
          "whether values come with a standard deviation")
      .def("__repr__", [](const ObjectiveHandle& h) {
        const sdk::Objective& o = h.get();
        return "<eqbench Objective dim=" + std::to_string(o.dim()) + " budget=" + std::to_string(o.budget()) +
               " evaluations=" + std::to_string(o.evaluations()) + ">";
      });
}

}  // namespace eqbench::python
