#pragma once
//! A reference through sampled poses: a C²-smooth cubic spline per coordinate (x, y, z, α),
//! the general path API for users' own motions and the contour scenario (docs/scenarios.md).

#include <vector>

#include <veloce/model.hpp>
#include <veloce/reference.hpp>

namespace veloce {

//! The spline's end conditions.
enum class SplineEnd {
  kRest,     //!< clamped: zero velocity at the first and last sample (a path from rest to rest)
  kNatural,  //!< natural: zero acceleration at both ends; the end velocity is whatever fits
};

//! Cubic spline through (t[i], X[i]), one per pose coordinate: C² (pose, velocity and
//! acceleration continuous) on [t[0], t[n−1]], exact at every sample. Before t[0] and after
//! t[n−1] the end pose is held at rest (with rest ends the velocity is continuous there, the
//! acceleration steps to zero). Joint-space samples come from the model as in
//! PointToPointTrajectory: q = IK(X), q̇ = J_m Ẋ, q̈ = J_m Ẍ + J̇_m Ẋ.
class SampledTrajectory final : public Reference {
 public:
  //! Throws InvalidArgument naming `t` or `X` when there are fewer than two samples, the
  //! sizes differ, a time is not finite, negative or not strictly increasing, a pose is not
  //! finite, or a sample or a point of the spline between samples (checked at 16 points per
  //! interval) is unreachable or singular.
  SampledTrajectory(const Model& model, std::vector<double> t, std::vector<Vec4> X,
                    SplineEnd end = SplineEnd::kRest);

  ReferenceSample sample(double t) const noexcept override;
  ReferenceSample sample_cartesian(double t) const noexcept override;
  ReferenceSample sample_without_qdd(double t) const noexcept override;
  double duration() const noexcept override { return t_.back(); }

  const std::vector<double>& times() const noexcept { return t_; }       //!< the knots [s]
  const std::vector<Vec4>& poses() const noexcept { return X_; }         //!< the samples
  SplineEnd end_condition() const noexcept { return end_; }

 private:
  Model model_;
  std::vector<double> t_;
  std::vector<Vec4> X_;
  std::vector<Vec4> M_;  // second derivative of the spline at each knot
  SplineEnd end_;
};

}  // namespace veloce
