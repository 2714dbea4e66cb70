#pragma once
//! Geometry and inertial parameters of the VELOCE robot (docs/model.md §1 and §3).

#include <array>
#include <string>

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

}  // namespace veloce
