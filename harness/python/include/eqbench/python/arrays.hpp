// numpy arrays in and out of eqbench's C++ code, for the `eqbench` module and the Python plugin:
// a waveform or a batch of points is read in place when it already has the C++ layout (float32
// samples, float64 points, C-contiguous) and converted once otherwise; anything that is not a
// numpy array of floats is a TypeError, a wrong shape a ValueError, never a crash.
#pragma once

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <cstddef>
#include <span>
#include <string>
#include <utility>

namespace eqbench::python {

namespace py = pybind11;

// A numpy array of `T` that the C++ code reads; `array` keeps the samples alive.
template <typename T>
struct ArrayView {
  py::array_t<T, py::array::c_style> array;
  std::span<const T> values() const { return {array.data(), static_cast<std::size_t>(array.size())}; }
};

namespace detail {

inline std::string DtypeText(const py::array& array) { return py::str(array.dtype()).cast<std::string>(); }

// `object` as a numpy array of float32 or float64, or a TypeError naming `what`.
inline py::array FloatArray(const py::handle& object, const char* what) {
  if (!py::isinstance<py::array>(object))
    throw py::type_error(std::string(what) + " must be a numpy array of float32 or float64, not " +
                         py::str(py::type::handle_of(object).attr("__name__")).cast<std::string>());
  py::array array = py::reinterpret_borrow<py::array>(object);
  const char kind = array.dtype().kind();
  const std::size_t bytes = static_cast<std::size_t>(array.itemsize());
  if (kind != 'f' || (bytes != 4 && bytes != 8))
    throw py::type_error(std::string(what) + " must be float32 or float64, not " + DtypeText(array));
  return array;
}

}  // namespace detail

// A 1-D waveform (volts) as float32 samples: in place for a contiguous float32 array, else a
// float32 copy (a float64 waveform is rounded to float32, as the CLI reads a float64 .npy).
inline ArrayView<float> WaveformView(const py::handle& object, const char* what = "the waveform") {
  py::array array = detail::FloatArray(object, what);
  if (array.ndim() != 1)
    throw py::value_error(std::string(what) + " must be 1-D (samples), not of shape " +
                          py::str(array.attr("shape")).cast<std::string>());
  return {py::array_t<float, py::array::c_style | py::array::forcecast>::ensure(array)};
}

// A batch of points in [0,1]^dim, row-major float64: shape (n, dim), or (dim,) for one point.
inline ArrayView<double> PointsView(const py::handle& object, std::size_t dim, const char* what = "the points") {
  py::array array = detail::FloatArray(object, what);
  const bool one = array.ndim() == 1 && static_cast<std::size_t>(array.shape(0)) == dim;
  const bool batch = array.ndim() == 2 && static_cast<std::size_t>(array.shape(1)) == dim;
  if (!one && !batch)
    throw py::value_error(std::string(what) + " must have shape (n, " + std::to_string(dim) + ") or (" +
                          std::to_string(dim) + ",), not " + py::str(array.attr("shape")).cast<std::string>());
  return {py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(array)};
}

// How many points a PointsView holds.
inline std::size_t PointCount(const ArrayView<double>& points, std::size_t dim) { return points.values().size() / dim; }

// A read-only numpy view of `values`, alive as long as `owner` (the object that holds the memory).
template <typename T>
py::array_t<T> ReadOnlyView(std::span<const T> values, py::handle owner) {
  py::array_t<T> view({static_cast<py::ssize_t>(values.size())}, {static_cast<py::ssize_t>(sizeof(T))}, values.data(),
                      owner);
  py::detail::array_proxy(view.ptr())->flags &= ~py::detail::npy_api::NPY_ARRAY_WRITEABLE_;
  return view;
}

}  // namespace eqbench::python
