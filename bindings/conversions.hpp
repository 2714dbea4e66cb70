#pragma once
//! numpy <-> Eigen conversions for the veloce_rt._core bindings.
//!
//! Every array argument goes through these helpers instead of pybind11's implicit Eigen
//! casters, so that a bad argument raises ValueError with a message naming it:
//!   "X: expected shape (4,), got (3,)", "tau: contains NaN or infinity".
//! Results come back as fresh, C-contiguous float64 numpy arrays (the simulation log's arrays
//! are the exception: read-only views of the C++ buffers, wrap_simulation.cpp).

#include <cmath>
#include <limits>
#include <sstream>
#include <string>

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <veloce/params.hpp>
#include <veloce/status.hpp>
#include <veloce/types.hpp>

namespace veloce::bindings {

namespace py = pybind11;

using DoubleArray = py::array_t<double, py::array::c_style | py::array::forcecast>;

//! "(4,)", "(3, 2)", "()": a numpy-style shape.
inline std::string shape_string(const py::array& a) {
  std::ostringstream s;
  s << "(";
  for (py::ssize_t i = 0; i < a.ndim(); ++i) {
    if (i > 0) s << ", ";
    s << a.shape(i);
  }
  if (a.ndim() == 1) s << ",";
  s << ")";
  return s.str();
}

//! The numpy dtype kind of obj as numpy reads it without casting ('f', 'i', 'u', 'b', 'c',
//! 'U', 'S', 'O', ...); Python scalars map to the kind of their numpy type.
inline char natural_kind(const py::handle& obj) {
  if (py::isinstance<py::array>(obj)) return py::reinterpret_borrow<py::array>(obj).dtype().kind();
  if (PyBool_Check(obj.ptr())) return 'b';
  if (PyLong_Check(obj.ptr())) return 'i';
  if (PyFloat_Check(obj.ptr())) return 'f';
  if (PyComplex_Check(obj.ptr())) return 'c';
  if (PyUnicode_Check(obj.ptr())) return 'U';
  if (PyBytes_Check(obj.ptr())) return 'S';
  const py::array a = py::array::ensure(obj);  // lists, tuples, numpy scalars, __array__
  if (!a) {
    PyErr_Clear();
    return 'O';
  }
  return a.dtype().kind();
}

//! obj as a float64 array, or ValueError("<name>: expected an array of numbers, got ...").
//! Strict: only real integer and floating dtypes pass; complex values (whose imaginary part
//! a cast would drop), strings ('1.5' is not a number here), bools and objects are refused.
inline DoubleArray as_double_array(const py::handle& obj, const char* name) {
  if (obj.is_none()) {
    throw py::value_error(std::string(name) + ": expected an array of numbers, got None");
  }
  const char kind = natural_kind(obj);
  if (kind != 'f' && kind != 'i' && kind != 'u') {
    const char* what = kind == 'c'   ? "complex values"
                       : kind == 'b' ? "bools"
                       : (kind == 'U' || kind == 'S') ? "strings"
                                                      : "objects";
    std::string text = py::str(py::repr(obj));
    if (text.size() > 80) text = text.substr(0, 77) + "...";
    throw py::value_error(std::string(name) + ": expected an array of numbers (real, not " + what + "), got " + text);
  }
  DoubleArray a = DoubleArray::ensure(obj);
  if (!a) {
    PyErr_Clear();
    throw py::value_error(std::string(name) + ": expected an array of numbers convertible to float64, got " +
                          std::string(py::str(py::repr(obj))));
  }
  return a;
}

inline void require_finite(const double* data, py::ssize_t n, const char* name) {
  for (py::ssize_t i = 0; i < n; ++i) {
    if (!std::isfinite(data[i])) throw py::value_error(std::string(name) + ": contains NaN or infinity");
  }
}

//! A finite 4-vector from anything numpy reads as shape (4,).
inline Vec4 to_vec4(const py::handle& obj, const char* name) {
  const DoubleArray a = as_double_array(obj, name);
  if (a.ndim() != 1 || a.shape(0) != 4) {
    throw py::value_error(std::string(name) + ": expected shape (4,), got " + shape_string(a));
  }
  require_finite(a.data(), 4, name);
  return Vec4(a.data()[0], a.data()[1], a.data()[2], a.data()[3]);
}

//! A finite 4-vector from a scalar (broadcast to all four joints) or from shape (4,).
inline Vec4 to_vec4_or_scalar(const py::handle& obj, const char* name) {
  const DoubleArray a = as_double_array(obj, name);
  if (a.ndim() == 0) {
    const double v = *a.data();
    require_finite(&v, 1, name);
    return Vec4::Constant(v);
  }
  if (a.ndim() != 1 || a.shape(0) != 4) {
    throw py::value_error(std::string(name) + ": expected a scalar or shape (4,), got " + shape_string(a));
  }
  require_finite(a.data(), 4, name);
  return Vec4(a.data()[0], a.data()[1], a.data()[2], a.data()[3]);
}

//! A finite 4x4 matrix from anything numpy reads as shape (4, 4).
inline Mat4 to_mat4(const py::handle& obj, const char* name) {
  const DoubleArray a = as_double_array(obj, name);
  if (a.ndim() != 2 || a.shape(0) != 4 || a.shape(1) != 4) {
    throw py::value_error(std::string(name) + ": expected shape (4, 4), got " + shape_string(a));
  }
  require_finite(a.data(), 16, name);
  Mat4 m;
  for (int i = 0; i < 4; ++i) {
    for (int j = 0; j < 4; ++j) m(i, j) = a.data()[4 * i + j];  // C order
  }
  return m;
}

//! A real number; finite unless allow_inf (then +-inf pass, NaN never does). A scalar only:
//! a Python or numpy number or a 0-d array; a sequence or array of one element ([1.0],
//! np.array([1.0])) is refused, not unwrapped (a scalar setting given as a list is a mistake).
inline double to_double(const py::handle& obj, const char* name, bool allow_inf = false) {
  const DoubleArray a = as_double_array(obj, name);
  if (a.ndim() != 0) {
    throw py::value_error(std::string(name) + ": expected a number, not a sequence or array, got shape " +
                          shape_string(a));
  }
  const double v = *a.data();
  if (std::isnan(v) || (!allow_inf && std::isinf(v))) {
    throw py::value_error(std::string(name) + ": expected a finite number, got " + std::string(py::str(py::repr(obj))));
  }
  return v;
}

//! An integer (Python int or numpy integer; floats and bools are rejected).
inline long long to_int(const py::handle& obj, const char* name) {
  if (PyBool_Check(obj.ptr()) || !PyIndex_Check(obj.ptr())) {
    throw py::value_error(std::string(name) + ": expected an integer, got " + std::string(py::str(py::repr(obj))));
  }
  const py::int_ i = py::reinterpret_steal<py::int_>(PyNumber_Index(obj.ptr()));
  if (!i) {  // e.g. a float or a non-scalar numpy array, whose type has __index__
    PyErr_Clear();
    throw py::value_error(std::string(name) + ": expected an integer, got " + std::string(py::str(py::repr(obj))));
  }
  int overflow = 0;
  const long long v = PyLong_AsLongLongAndOverflow(i.ptr(), &overflow);
  if (overflow != 0) throw py::value_error(std::string(name) + ": integer out of range");
  return v;
}

//! A bool (Python bool, numpy bool, or the integers 0 and 1; strings and None are refused).
inline bool to_bool(const py::handle& obj, const char* name) {
  if (PyBool_Check(obj.ptr())) return obj.ptr() == Py_True;
  const py::module_ np = py::module_::import("numpy");
  if (py::isinstance(obj, np.attr("bool_"))) return PyObject_IsTrue(obj.ptr()) == 1;
  if (PyIndex_Check(obj.ptr())) {
    const long long v = to_int(obj, name);
    if (v == 0 || v == 1) return v == 1;
  }
  throw py::value_error(std::string(name) + ": expected a bool, got " + std::string(py::str(py::repr(obj))));
}

//! A new numpy float64 array of shape (4,).
inline py::array_t<double> to_numpy(const Vec4& v) {
  py::array_t<double> out(4);
  double* d = out.mutable_data();
  for (int i = 0; i < 4; ++i) d[i] = v[i];
  return out;
}

//! A new C-contiguous numpy float64 array of shape (4, 4).
inline py::array_t<double> to_numpy(const Mat4& m) {
  py::array_t<double> out({py::ssize_t{4}, py::ssize_t{4}});
  double* d = out.mutable_data();
  for (int i = 0; i < 4; ++i) {
    for (int j = 0; j < 4; ++j) d[4 * i + j] = m(i, j);
  }
  return out;
}

//! The Params behind an optional `params` argument: None gives the defaults, a
//! VeloceParams is copied, anything else is a ValueError naming the argument.
inline Params params_from(const py::handle& obj, const char* name = "params") {
  if (obj.is_none()) return Params{};
  try {
    return py::cast<Params>(obj);
  } catch (const py::cast_error&) {
    throw py::value_error(std::string(name) + ": expected a VeloceParams or None, got " +
                          std::string(py::str(py::repr(obj))));
  }
}

//! Raises ValueError("<args>: too large in magnitude: <function> is not finite in float64")
//! when a computation from finite inputs overflowed: a result is never a NaN or an infinity
//! handed back silently. `args` names the argument(s) that can cause it, as Python spells them.
inline void require_finite_result(const double* data, py::ssize_t n, const char* args, const char* function) {
  for (py::ssize_t i = 0; i < n; ++i) {
    if (!std::isfinite(data[i])) {
      throw py::value_error(std::string(args) + ": too large in magnitude: the result of " + function +
                            " is not finite in float64");
    }
  }
}
inline void require_finite_result(const Vec4& v, const char* args, const char* function) {
  require_finite_result(v.data(), 4, args, function);
}
inline void require_finite_result(double v, const char* args, const char* function) {
  require_finite_result(&v, 1, args, function);
}

//! Raises ValueError("<what>: <status text>") unless status is ok.
inline void check(ModelStatus status, const char* what) {
  if (status != ModelStatus::kOk) throw py::value_error(std::string(what) + ": " + to_string(status));
}

}  // namespace veloce::bindings
