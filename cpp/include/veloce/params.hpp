#pragma once
//! Geometry and inertial parameters of the VELOCE robot (docs/model.md §1 and §3).

#include <array>
#include <string>
#include <veloce/field_list.hpp>

namespace veloce {

//! Physical parameters of the robot. Defaults are the project's reference robot:
//! Table I of the seed for masses and inertias, docs/model.md §1 for the geometry.
struct Params {
  // Geometry
  double base_radius = 0.30;      //!< R: distance of each motor axis from the centre [m]
  double arm_length = 0.30;       //!< L_a: motor axis to elbow [m]
  double forearm_length = 0.80;   //!< L_f: elbow to plate joint [m]
  double plate_radius = 0.10;     //!< r: plate joint distance from the plate centre [m]
  double screw_lead = 0.10;       //!< lead of the screw between the plate parts [m/rev]
  double upper_offset = 0.0;      //!< h_0: height of the upper part over the lower one at α = 0 [m]
  std::array<double, 4> actuator_azimuths = {0.0, 1.5707963267948966, 3.141592653589793,
                                             4.71238898038469};  //!< θ_i [rad]
  std::array<bool, 4> drives_upper = {true, false, true, false};  //!< δ_i: chain i drives the upper part

  // Masses and inertias (Table I)
  double plate_mass = 0.257;        //!< M_tp: travelling plate, both parts [kg]
  double forearm_mass = 0.080;      //!< M_forearm: one forearm [kg]
  double actuator_inertia = 0.041;  //!< I_act: one motor rotor [kg m^2]
  double arm_inertia = 0.0053;      //!< I_arm: one arm about the motor axis [kg m^2]
  double tool_inertia = 1e-5;       //!< I_tool: rotating tool about z [kg m^2]
  double upper_mass_share = 0.5;    //!< share of the plate mass M carried by the upper part [-]
  double payload_mass = 0.0;        //!< extra mass carried by the lower part [kg]
  double gravity = 9.81;            //!< g, acting along -z [m/s^2]

  //! An empty string when the parameters describe a buildable robot, otherwise a
  //! message naming the first offending field and why.
  std::string validation_error() const;

  //! Throws InvalidArgument with validation_error() when it is not empty.
  void validate() const;
};

//! The field list of Params (field_list.hpp).
template <class S, class V, field_list_for<S, Params> = 0>
void visit_fields(S& s, V&& v) {
  v("base_radius", s.base_radius, field_doc("R: distance of each motor axis from the centre [m]"));
  v("arm_length", s.arm_length, field_doc("L_a: motor axis to elbow [m]"));
  v("forearm_length", s.forearm_length, field_doc("L_f: elbow to plate joint [m]"));
  v("plate_radius", s.plate_radius, field_doc("r: plate joint distance from the plate centre [m]"));
  v("screw_lead", s.screw_lead, field_doc("lead of the screw between the plate parts [m/rev]"));
  v("upper_offset", s.upper_offset, field_doc("h_0: height of the upper plate part over the lower one at alpha = 0 [m]"));
  v("actuator_azimuths", s.actuator_azimuths, field_doc("theta_i: azimuth of each actuator, shape (4,) [rad]"));
  v("drives_upper", s.drives_upper, field_doc("delta_i: whether chain i drives the upper plate part, 4 bools"));
  v("plate_mass", s.plate_mass, field_doc("M_tp: travelling plate, both parts [kg]"));
  v("forearm_mass", s.forearm_mass, field_doc("M_forearm: one forearm [kg]"));
  v("actuator_inertia", s.actuator_inertia, field_doc("I_act: one motor rotor [kg m^2]"));
  v("arm_inertia", s.arm_inertia, field_doc("I_arm: one arm about the motor axis [kg m^2]"));
  v("tool_inertia", s.tool_inertia, field_doc("I_tool: rotating tool about z [kg m^2]"));
  v("upper_mass_share", s.upper_mass_share, field_doc("share of the plate mass M carried by the upper part, in (0, 1) [-]"));
  v("payload_mass", s.payload_mass, field_doc("extra mass carried by the lower plate part [kg]"));
  v("gravity", s.gravity, field_doc("g, acting along -z [m/s^2]"));
}

}  // namespace veloce
