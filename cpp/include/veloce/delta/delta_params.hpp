#pragma once
//! Parameters of the 3-DOF Delta robot (issue 21; docs/delta.md §1, §3).
//!
//! A plain value type: defaults are the robot, validate() says what is wrong with
//! a modified one. The derived quantities of the simplified dynamics (docs/model.md §3's
//! assumptions) are member functions so that the kernels and the documentation cannot
//! disagree on them.

#include <cmath>

namespace veloce::delta {

struct DeltaParams {
  double base_radius = 0.200;         //!< R_b: base centre to motor axis [m]
  double platform_radius = 0.050;     //!< R_e: platform centre to forearm joint [m]
  double arm_length = 0.300;          //!< L_a: motor axis to elbow [m]
  double forearm_length = 0.800;      //!< L_b: elbow to platform joint [m]
  double arm_mass = 0.35;             //!< m_a: upper arm, a uniform rod [kg]
  double actuator_inertia = 0.005;    //!< I_act: rotor and gearbox, per motor [kg m^2]
  double forearm_mass = 0.10;         //!< m_f: one parallelogram pair [kg]
  double platform_mass = 0.30;        //!< platform with gripper [kg]
  double payload_mass = 0.0;          //!< carried load, on the platform [kg]
  double gravity = 9.81;              //!< g, acting along -z [m/s^2]
  int encoder_counts_per_rev = 20000; //!< 5000 pulses x 4 (quadrature)
  double torque_limit = 20.0;         //!< symmetric motor limit [N m]

  //! I_arm = m_a L_a^2 / 3: the rod about its end, the motor axis.
  constexpr double arm_inertia() const noexcept { return arm_mass * arm_length * arm_length / 3.0; }

  //! I_tot = I_act + I_arm + L_a^2 m_f / 2: half of each forearm rides at its elbow.
  constexpr double motor_inertia() const noexcept {
    return actuator_inertia + arm_inertia() + arm_length * arm_length * forearm_mass / 2.0;
  }

  //! m_p = m_platform + 3 m_f / 2 + payload: the other halves ride with the platform.
  constexpr double platform_point_mass() const noexcept {
    return platform_mass + 1.5 * forearm_mass + payload_mass;
  }

  //! (L_a m_f / 2 + m_a L_a / 2) g: the arm's gravity moment is G_q,i = -this * cos q_i.
  constexpr double arm_gravity_moment() const noexcept {
    return (arm_length * forearm_mass / 2.0 + arm_mass * arm_length / 2.0) * gravity;
  }

  //! Empty string when usable, else a message naming the field. No allocation: the
  //! messages are literals, so this may run anywhere.
  const char* validate() const noexcept {
    const auto finite = [](double v) { return std::isfinite(v); };
    if (!finite(base_radius) || !(base_radius > 0)) return "base_radius must be finite and > 0";
    if (!finite(platform_radius) || !(platform_radius > 0)) return "platform_radius must be finite and > 0";
    if (!finite(arm_length) || !(arm_length > 0)) return "arm_length must be finite and > 0";
    if (!finite(forearm_length) || !(forearm_length > 0)) return "forearm_length must be finite and > 0";
    if (!finite(arm_mass) || !(arm_mass >= 0)) return "arm_mass must be finite and >= 0";
    if (!finite(actuator_inertia) || !(actuator_inertia >= 0)) return "actuator_inertia must be finite and >= 0";
    if (!finite(forearm_mass) || !(forearm_mass >= 0)) return "forearm_mass must be finite and >= 0";
    if (!finite(platform_mass) || !(platform_mass >= 0)) return "platform_mass must be finite and >= 0";
    if (!finite(payload_mass) || !(payload_mass >= 0)) return "payload_mass must be finite and >= 0";
    if (!finite(gravity) || !(gravity >= 0)) return "gravity must be finite and >= 0";
    if (!(encoder_counts_per_rev > 0)) return "encoder_counts_per_rev must be > 0";
    if (!finite(torque_limit) || !(torque_limit > 0)) return "torque_limit must be finite and > 0";
    // With both zero the mass matrices vanish and the forward dynamics has no solution.
    if (!(motor_inertia() > 0 || platform_point_mass() > 0)) {
      return "impossible dynamics: motor_inertia and platform_point_mass are both zero";
    }
    // Home (q = 0) needs the forearm to reach from the elbow, R_b + L_a out, to the
    // platform joint, R_e out: L_b > |R_b + L_a - R_e| (equality: forearm horizontal,
    // a parallel singularity).
    if (!(forearm_length > std::abs(base_radius + arm_length - platform_radius))) {
      return "impossible geometry: forearm_length must exceed |base_radius + arm_length - platform_radius|";
    }
    return "";
  }

  bool valid() const noexcept { return validate()[0] == '\0'; }
};

}  // namespace veloce::delta
