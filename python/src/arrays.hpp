#pragma once
// NumPy <-> obspace conversions shared by the extension modules: points come in as (n, 2) arrays
// of x, y rows [m] (a single point may be a (2,) array), and every shape is checked here, at the
// edge, with a one-line message that names the argument.

#include <string>
#include <vector>

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <obspace/obstacle_space/error.hpp>
#include <obspace/obstacle_space/samples.hpp>

namespace obspace::python {

namespace py = pybind11;
using Array = py::array_t<double, py::array::c_style | py::array::forcecast>;

// Rows of an (n, 2) array (or one (2,) point when single is given: *single says which it was).
inline PointMatrix toPoints(const Array& a, const char* what, bool* single = nullptr) {
  if (single)
    *single = a.ndim() == 1;
  if (a.ndim() == 1 && single && a.shape(0) == 2) {
    PointMatrix p(1, 2);
    p(0, 0) = a.at(0);
    p(0, 1) = a.at(1);
    return p;
  }
  if (a.ndim() != 2 || a.shape(1) != 2) {
    std::string shape = "(";
    for (py::ssize_t k = 0; k < a.ndim(); ++k)
      shape += (k ? ", " : "") + std::to_string(a.shape(k));
    shape += a.ndim() == 1 ? ",)" : ")";
    throw InvalidInput(std::string(what) +
                       ": expected an (n, 2) array of x, y rows [m], got shape " + shape);
  }
  const auto r = a.unchecked<2>();
  PointMatrix p(r.shape(0), 2);
  for (py::ssize_t i = 0; i < r.shape(0); ++i) {
    p(i, 0) = r(i, 0);
    p(i, 1) = r(i, 1);
  }
  return p;
}

// Query points: as toPoints, and every coordinate finite (a NaN query has no answer).
inline PointMatrix toQueryPoints(const Array& a, const char* what, bool* single) {
  PointMatrix p = toPoints(a, what, single);
  for (Eigen::Index i = 0; i < p.rows(); ++i)
    if (!p.row(i).allFinite())
      throw InvalidInput(std::string(what) + ": row " + std::to_string(i) +
                         " has a NaN or infinite coordinate");
  return p;
}

inline py::array_t<double> fromPoints(const PointMatrix& p) {
  py::array_t<double> out({static_cast<py::ssize_t>(p.rows()), py::ssize_t{2}});
  auto w = out.mutable_unchecked<2>();
  for (Eigen::Index i = 0; i < p.rows(); ++i) {
    w(i, 0) = p(i, 0);
    w(i, 1) = p(i, 1);
  }
  return out;
}

inline py::array_t<double> fromVertices(const std::vector<Point2>& v) {
  py::array_t<double> out({static_cast<py::ssize_t>(v.size()), py::ssize_t{2}});
  auto w = out.mutable_unchecked<2>();
  for (std::size_t i = 0; i < v.size(); ++i) {
    w(i, 0) = v[i].x();
    w(i, 1) = v[i].y();
  }
  return out;
}

// One value per row: a NumPy array, or a Python scalar when the query was a single point.
template <typename T, typename F>
py::object perRow(const PointMatrix& p, bool single, F&& f) {
  std::vector<T> values(static_cast<std::size_t>(p.rows()));
  {
    py::gil_scoped_release release;
    for (Eigen::Index i = 0; i < p.rows(); ++i)
      values[static_cast<std::size_t>(i)] = f(i);
  }
  if (single)
    return py::cast(static_cast<T>(values.front()));
  py::array_t<T> out(static_cast<py::ssize_t>(values.size()));
  std::copy(values.begin(), values.end(), out.mutable_data());
  return out;
}

// f(point) for each query point of an (m, 2) array (an array back), or of one (2,) point (a
// scalar back).
template <typename T, typename F>
py::object eachPoint(const Array& points, F&& f) {
  bool single = false;
  const PointMatrix p = toQueryPoints(points, "points", &single);
  return perRow<T>(p, single, [&](Eigen::Index i) { return f(Point2(p.row(i).transpose())); });
}

// InvalidInput as ValueError with its one-line message (the CLI prints the same after
// "obspace: error: "), MissingFile as FileNotFoundError. Each module registers it once.
inline void registerExceptions() {
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p)
        std::rethrow_exception(p);
    } catch (const MissingFile& e) {
      PyErr_SetString(PyExc_FileNotFoundError, e.what());
    } catch (const InvalidInput& e) {
      PyErr_SetString(PyExc_ValueError, e.what());
    }
  });
}

}  // namespace obspace::python
