#pragma once
//! PD plus the inverse-dynamics feedforward of the desired trajectory: the computed-torque
//! baseline of industrial robots (docs/controllers.md).

#include <string>

#include <veloce/controller.hpp>
#include <veloce/model.hpp>
#include <veloce/pd_controller.hpp>
#include <veloce/structural_compliance.hpp>
#include <veloce/field_list.hpp>

namespace veloce {

//! Settings of the PD + feedforward controller. The PD part defaults to Table II's gains.
struct PdFeedforwardSettings {
  PdSettings pd;                  //!< gains, output saturation and plausibility limits
  double feedforward_scale = 1.0;  //!< factor on the inverse-dynamics torque [-]; 0: plain PD
  //! The arm chains' first structural mode [Hz] (structural_compliance.hpp): the PD term tracks
  //! the reference shifted by the deflection it needs; 0: a rigid robot.
  double structural_mode_hz = 0.0;

  //! Empty when valid, otherwise a message naming the field ("pd.kp: ...").
  std::string validation_error() const;
};

//! The field list of PdFeedforwardSettings (field_list.hpp).
template <class S, class V, field_list_for<S, PdFeedforwardSettings> = 0>
void visit_fields(S& s, V&& v) {
  v("pd", s.pd, field_doc("gains, output saturation and plausibility limits"));
  v("feedforward_scale", s.feedforward_scale,
    field_doc("factor on the inverse-dynamics feedforward (1: full, 0: plain PD) [-]"));
  v("structural_mode_hz", s.structural_mode_hz,
    field_doc("the arm chains' first structural mode [Hz] (datasheet or tap test): the motors track the reference shifted by the deflection it needs; 0: rigid"));
}

//! Γ = Sat(s_ff Γ_ID(X_d, Ẋ_d, Ẍ_d) + Kp (q_d − q) + Kd (q̇_d − q̇)), with Γ_ID the
//! inverse dynamics of the controller's (nominal) model at the reference sample, i.e.
//! M(q_d) q̈_d + N(q_d, q̇_d) q̇_d + G(q_d). On a plant that is the model, started on the
//! trajectory, the feedforward alone tracks it; the PD corrects what the model lacks. With
//! structural_mode_hz, q_d and q̇_d are the motor-side reference (structural_compliance.hpp).
class PdFeedforwardController final : public Controller {
 public:
  //! Throws InvalidArgument when the settings are invalid.
  explicit PdFeedforwardController(const Model& model = Model{},
                                   const PdFeedforwardSettings& settings = PdFeedforwardSettings{});

  //! A bad measurement, a non-finite time, or a reference sample the model cannot evaluate,
  //! latches a fault (zero torque) as the PD does.
  StepInfo step(const Measurement& measurement, const Reference& reference, double t,
                Vec4& torque) noexcept override;
  void reset() noexcept override { faulted_ = false; }
  const char* name() const noexcept override { return "pd_ff"; }
  bool faulted() const noexcept override { return faulted_; }
  PlausibilityLimits plausibility_limits() const noexcept override {
    return {settings_.pd.max_joint_angle, settings_.pd.max_joint_velocity};
  }

  const PdFeedforwardSettings& settings() const noexcept { return settings_; }
  const Model& model() const noexcept { return model_; }
  //! Γ_ID s_ff of the last step, before saturation [N m].
  const Vec4& feedforward_torque() const noexcept { return feedforward_; }

 private:
  Model model_;
  PdFeedforwardSettings settings_;
  DeflectionCompensation compensation_;
  Vec4 feedforward_ = Vec4::Zero();
  bool faulted_ = false;
};

}  // namespace veloce
