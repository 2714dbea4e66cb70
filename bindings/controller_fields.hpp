#pragma once
//! Helpers of the controller bindings. The settings classes come from the structs' field
//! lists (settings_class.hpp).

#include <string>
#include <utility>

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <veloce/ex_fast_nmpc_pd.hpp>
#include <veloce/pd_controller.hpp>
#include <veloce/pd_feedforward.hpp>

#include "conversions.hpp"
#include "fields.hpp"
#include "settings_class.hpp"

namespace veloce::bindings {

//! A 4-vector of shape (4,) whose values may be NaN or infinite: measurements handed to a
//! controller on purpose (fault injection), so only the shape is checked.
inline Vec4 to_vec4_unchecked(const py::handle& obj, const char* name) {
  const DoubleArray a = as_double_array(obj, name);
  if (a.ndim() != 1 || a.shape(0) != 4) {
    throw py::value_error(std::string(name) + ": expected shape (4,), got " + shape_string(a));
  }
  return Vec4(a.data()[0], a.data()[1], a.data()[2], a.data()[3]);
}

//! A decision vector as a numpy array of its length.
inline py::array_t<double> to_numpy_vector(const DecisionVector& v) {
  py::array_t<double> out(v.size());
  for (Eigen::Index i = 0; i < v.size(); ++i) out.mutable_data()[i] = v[i];
  return out;
}

}  // namespace veloce::bindings
