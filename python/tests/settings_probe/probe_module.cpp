// A test-only extension module: one settings struct that exists nowhere else, and a controller
// built on it, bound by the same generic code as veloce_rt._core's settings classes and
// controller constructors (bindings/settings_class.hpp). The test
// python/tests/test_settings_fields.py compiles it and checks that every field of the list
// below shows up in Python (attributes, keywords, field_names, schema, the controller's
// keywords) and in the TOML schema of veloce_rt.config, with no other edit.

#include <limits>

#include <pybind11/pybind11.h>

#include <veloce/error.hpp>
#include <veloce/field_list.hpp>

#include "settings_class.hpp"

namespace py = pybind11;

namespace probe {

enum class Mode { kFast, kSlow };
constexpr std::array<veloce::EnumName<Mode>, 2> enum_names(Mode) {
  return {{{"fast", Mode::kFast}, {"slow", Mode::kSlow}}};
}

struct InnerSettings {
  double gain = 1.5;
  int steps = 3;
  std::string validation_error() const { return steps >= 1 ? "" : "steps must be >= 1, got " + std::to_string(steps); }
};
template <class S, class V, veloce::field_list_for<S, InnerSettings> = 0>
void visit_fields(S& s, V&& v) {
  v("gain", s.gain, veloce::field_doc("a gain [-]").flat_name("inner_gain"));
  v("steps", s.steps, veloce::field_doc("a count"));
}

struct ProbeSettings {
  InnerSettings inner;
  bool enabled = true;
  Mode mode = Mode::kFast;
  veloce::Vec4 weights = veloce::Vec4::Constant(2.0);
  double limit = std::numeric_limits<double>::infinity();
  double added_later = 0.25;  // the field "added to the struct"
  std::string validation_error() const {
    const std::string e = inner.validation_error();
    if (!e.empty()) return "inner." + e;
    return added_later >= 0 ? "" : "added_later must be >= 0, got " + std::to_string(added_later);
  }
};
template <class S, class V, veloce::field_list_for<S, ProbeSettings> = 0>
void visit_fields(S& s, V&& v) {
  v("inner", s.inner, veloce::field_doc("nested"));
  v("enabled", s.enabled, veloce::field_doc("on or off").flat_name("probe"));
  v("mode", s.mode, veloce::field_doc("'fast' or 'slow'"));
  v("weights", s.weights, veloce::field_doc("scalar or (4,)"));
  v("limit", s.limit, veloce::field_doc("inf or None: none").allow_infinity());
  v("added_later", s.added_later, veloce::field_doc("the field the test adds [s]"));
}

// A controller as the library's are: it owns its settings and validates them once, at
// construction, throwing InvalidArgument with the settings' message (as veloce::validated does;
// this module does not link the library, so it throws itself).
class ProbeController {
 public:
  explicit ProbeController(const ProbeSettings& s) : settings_(s) {
    if (const std::string e = s.validation_error(); !e.empty()) throw veloce::InvalidArgument("probe settings: " + e);
  }
  const ProbeSettings& settings() const { return settings_; }

 private:
  ProbeSettings settings_;
};

}  // namespace probe

PYBIND11_MODULE(settings_probe, m) {
  namespace vb = veloce::bindings;
  py::class_<probe::InnerSettings> inner(m, "InnerSettings");
  vb::def_settings_from_list<probe::InnerSettings>(inner, "InnerSettings", false);
  py::class_<probe::ProbeSettings> cls(m, "ProbeSettings");
  vb::def_settings_from_list<probe::ProbeSettings>(cls, "ProbeSettings");
  py::class_<probe::ProbeController> controller(m, "ProbeController");
  controller.def(py::init([](const py::object& settings, const py::kwargs& kwargs) {
                   const probe::ProbeSettings s =
                       vb::controller_settings<probe::ProbeSettings>(settings, kwargs, "ProbeController");
                   return vb::construct_validated(s, kwargs, [&] { return probe::ProbeController(s); });
                 }),
                 py::arg("settings") = py::none());
  controller.def_property_readonly("settings", &probe::ProbeController::settings);
}
