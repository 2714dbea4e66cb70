#pragma once
//! The standard joint-space PD of the seed (Table II), the paper's baseline.

#include <string>

#include <veloce/controller.hpp>
#include <veloce/field_list.hpp>

namespace veloce {

//! Settings of the joint-space PD. Defaults: Table II of the seed.
struct PdSettings {
  double kp = 4000.0;         //!< proportional gain [N m/rad]
  double kd = 110.0;          //!< derivative gain [N m s/rad]
  double torque_limit = 8.0;  //!< symmetric saturation of the output [N m]
  double max_joint_angle = 3.2;       //!< |q| beyond this is a bad measurement [rad]
  double max_joint_velocity = 200.0;  //!< |q̇| beyond this is a bad measurement [rad/s]

  //! Empty when valid, otherwise a message naming the field.
  std::string validation_error() const;
};

//! The field list of PdSettings (field_list.hpp).
template <class S, class V, field_list_for<S, PdSettings> = 0>
void visit_fields(S& s, V&& v) {
  v("kp", s.kp, field_doc("proportional gain [N m/rad]"));
  v("kd", s.kd, field_doc("derivative gain [N m s/rad]"));
  v("torque_limit", s.torque_limit, field_doc("saturation of the output torque [N m]"));
  v("max_joint_angle", s.max_joint_angle, field_doc("|q| beyond this is a bad measurement (fault) [rad]"));
  v("max_joint_velocity", s.max_joint_velocity, field_doc("|qd| beyond this is a bad measurement (fault) [rad/s]"));
}

//! Γ = Sat(Kp (q_d − q) + Kd (q̇_d − q̇)).
class PdController final : public Controller {
 public:
  //! Throws InvalidArgument when the settings are invalid.
  explicit PdController(const PdSettings& settings = PdSettings{});

  StepInfo step(const Measurement& measurement, const Reference& reference, double t,
                Vec4& torque) noexcept override;
  void reset() noexcept override { faulted_ = false; }
  const char* name() const noexcept override { return "pd"; }
  bool faulted() const noexcept override { return faulted_; }
  PlausibilityLimits plausibility_limits() const noexcept override {
    return {settings_.max_joint_angle, settings_.max_joint_velocity};
  }

  const PdSettings& settings() const noexcept { return settings_; }

 private:
  PdSettings settings_;
  bool faulted_ = false;
};

//! The unsaturated PD law Kp (q_d − q) + Kd (q̇_d − q̇) of one joint, the one of the library:
//! the PD controller, the NMPC-PD's Γ_PD and the predicted PD term inside the NMPC's prediction
//! (there on forward-mode AD scalars, so S is generic).
template <class S>
S pd_law(const PdSettings& s, const S& q, const S& qd, double q_des, double qd_des) {
  return s.kp * (q_des - q) + s.kd * (qd_des - qd);
}

//! The PD law on the four joints.
inline Vec4 pd_law(const PdSettings& s, const Vec4& q, const Vec4& qd, const Vec4& q_des,
                   const Vec4& qd_des) noexcept {
  Vec4 out;
  for (int j = 0; j < 4; ++j) out[j] = pd_law(s, q[j], qd[j], q_des[j], qd_des[j]);
  return out;
}

//! True when a measurement is finite and inside the plausible joint range.
bool measurement_plausible(const Measurement& m, double max_angle, double max_velocity) noexcept;

}  // namespace veloce
