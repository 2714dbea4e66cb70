#include <veloce/params.hpp>

#include <cmath>
#include <sstream>

#include <veloce/error.hpp>

namespace veloce {

namespace {

bool positive(double v) { return std::isfinite(v) && v > 0.0; }
bool non_negative(double v) { return std::isfinite(v) && v >= 0.0; }

}  // namespace

std::string Params::validation_error() const {
  // Upper bounds: a robot of this kind, generously (a 1e308 kg plate passed the sign check
  // and surfaced later as a "singular" pose when M_tot overflowed). 10 m, 1000 kg, 100 kg m^2
  // and 100 m/s^2 keep every product of the dynamics far inside float64.
  constexpr double kMaxLength = 10.0, kMaxMass = 1000.0, kMaxInertia = 100.0, kMaxGravity = 100.0;
  struct Field {
    const char* name;
    double value;
    bool strictly_positive;
    double max;
    const char* unit;
    double min = 0.0;  // > 0: a lower bound too (a 1e-300 m arm is no chain)
  };
  constexpr double kMinLength = 1e-3;
  const Field fields[] = {
      {"base_radius", base_radius, true, kMaxLength, "m", kMinLength},
      {"arm_length", arm_length, true, kMaxLength, "m", kMinLength},
      {"forearm_length", forearm_length, true, kMaxLength, "m", kMinLength},
      {"plate_radius", plate_radius, false, kMaxLength, "m"},
      {"screw_lead", screw_lead, true, kMaxLength, "m", kMinLength},
      {"plate_mass", plate_mass, true, kMaxMass, "kg"},
      {"forearm_mass", forearm_mass, false, kMaxMass, "kg"},
      {"actuator_inertia", actuator_inertia, true, kMaxInertia, "kg m^2"},
      {"arm_inertia", arm_inertia, false, kMaxInertia, "kg m^2"},
      {"tool_inertia", tool_inertia, true, kMaxInertia, "kg m^2"},
      {"payload_mass", payload_mass, false, kMaxMass, "kg"},
      {"gravity", gravity, false, kMaxGravity, "m/s^2"},
  };
  for (const Field& f : fields) {
    const bool good = f.strictly_positive ? positive(f.value) : non_negative(f.value);
    if (!good) {
      std::ostringstream msg;
      msg << f.name << " must be " << (f.strictly_positive ? "positive" : "non-negative")
          << " and finite, got " << f.value;
      return msg.str();
    }
    if (f.value > f.max || f.value < f.min) {
      std::ostringstream msg;
      msg << f.name << " must be ";
      if (f.min > 0.0) msg << ">= " << f.min << " and ";
      msg << "<= " << f.max << " " << f.unit << ", got " << f.value;
      return msg.str();
    }
  }
  if (!(std::abs(upper_offset) <= kMaxLength)) {
    std::ostringstream msg;
    msg << "upper_offset must be finite with |upper_offset| <= " << kMaxLength << " m, got " << upper_offset;
    return msg.str();
  }
  if (!(upper_mass_share > 0.0 && upper_mass_share < 1.0)) {
    std::ostringstream msg;
    msg << "upper_mass_share must lie in (0, 1), got " << upper_mass_share;
    return msg.str();
  }
  for (double a : actuator_azimuths) {
    if (!std::isfinite(a)) return "actuator_azimuths must be finite";
  }
  int upper = 0;
  for (bool d : drives_upper) upper += d ? 1 : 0;
  if (upper == 0 || upper == 4) {
    return "drives_upper must mark at least one and at most three chains as driving the "
           "upper plate part, otherwise the rotation α is not actuated";
  }
  // The home pose (q = 0) needs the forearm to reach down from the horizontal elbow.
  const double reach = base_radius + arm_length - plate_radius;
  if (!(forearm_length > std::abs(reach))) {
    std::ostringstream msg;
    msg << "impossible geometry: forearm_length (" << forearm_length
        << ") must exceed |base_radius + arm_length - plate_radius| (" << std::abs(reach)
        << ") for the home pose q = 0 to exist";
    return msg.str();
  }
  return {};
}

void Params::validate() const {
  require_valid(validation_error(), "params");  // counted, as every settings check
}

}  // namespace veloce
