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
  struct Field {
    const char* name;
    double value;
    bool strictly_positive;
  };
  const Field fields[] = {
      {"base_radius", base_radius, true},     {"arm_length", arm_length, true},
      {"forearm_length", forearm_length, true}, {"plate_radius", plate_radius, false},
      {"screw_lead", screw_lead, true},       {"plate_mass", plate_mass, true},
      {"forearm_mass", forearm_mass, false},  {"actuator_inertia", actuator_inertia, true},
      {"arm_inertia", arm_inertia, false},    {"tool_inertia", tool_inertia, true},
      {"payload_mass", payload_mass, false},  {"gravity", gravity, false},
  };
  for (const Field& f : fields) {
    const bool good = f.strictly_positive ? positive(f.value) : non_negative(f.value);
    if (!good) {
      std::ostringstream msg;
      msg << f.name << " must be " << (f.strictly_positive ? "positive" : "non-negative")
          << " and finite, got " << f.value;
      return msg.str();
    }
  }
  if (!std::isfinite(upper_offset)) return "upper_offset must be finite";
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
