// Bridge from Python progress/cancel callables to optimaltin::Progress, and array helpers.
//
// Native work runs with the GIL released; the Progress callback re-acquires it (at most every
// ~50 ms) to call progress(fraction) and is_canceled().
#pragma once

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <string>

#include "optimaltin/predicates.hpp"
#include "optimaltin/progress.hpp"

namespace py = pybind11;

inline optimaltin::Progress make_progress(py::object progress, py::object is_canceled) {
  if (progress.is_none() && is_canceled.is_none()) return optimaltin::Progress();
  return optimaltin::Progress([progress, is_canceled](double fraction) {
    py::gil_scoped_acquire gil;
    if (!progress.is_none()) progress(fraction);
    return is_canceled.is_none() || !is_canceled().cast<bool>();
  });
}

using PointArray = py::array_t<double, py::array::c_style | py::array::forcecast>;
using IndexArray = py::array_t<std::int32_t, py::array::c_style | py::array::forcecast>;

// The (n, 2) float64 array as Points (same memory layout: two doubles per row).
inline const optimaltin::Point* as_points(const PointArray& xy, const char* name) {
  if (xy.ndim() != 2 || xy.shape(1) != 2)
    throw py::value_error(std::string(name) + " must have shape (n, 2)");
  static_assert(sizeof(optimaltin::Point) == 2 * sizeof(double), "Point must be two doubles");
  return reinterpret_cast<const optimaltin::Point*>(xy.data());
}

// A numpy array owning a moved std::vector (no copy).
template <class T>
py::array_t<T> to_numpy(std::vector<T>&& v, std::vector<py::ssize_t> shape) {
  auto* owner = new std::vector<T>(std::move(v));
  py::capsule free_when_done(owner, [](void* p) { delete static_cast<std::vector<T>*>(p); });
  return py::array_t<T>(shape, owner->data(), free_when_done);
}
