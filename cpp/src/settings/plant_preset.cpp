#include <veloce/settings/plant_preset.hpp>

#include <cmath>

namespace veloce::settings {

const std::vector<std::string>& plant_table_keys() {
  static const std::vector<std::string> keys = {"ideal", "realistic", "label", "robot", "robot_error"};
  return keys;
}

FieldErrors read_plant_table(const toml::table& table, PlantTable& out) {
  FieldErrors errors;
  for (const char* flag : {"ideal", "realistic"}) {
    if (const toml::node* n = table.get(flag)) {
      if (!n->is_boolean()) {
        errors.push_back({flag, "expected true or false, got " + describe(*n)});
      } else {
        (flag[0] == 'i' ? out.ideal : out.realistic) = n->as_boolean()->get();
      }
    }
  }
  if (const toml::node* n = table.get("label")) {
    if (!n->is_string()) {
      errors.push_back({"label", "expected a string, got " + describe(*n)});
    } else {
      out.label = n->as_string()->get();
    }
  }
  if (out.ideal && out.realistic) errors.push_back({"", "ideal and realistic exclude each other"});
  if (out.ideal) out.options = PlantOptions::ideal();
  if (out.realistic) out.options = PlantOptions::realistic(out.options.seed);
  FieldErrors e = apply(out.options, table, plant_table_keys(), "", &out.options_typed);
  errors.insert(errors.end(), e.begin(), e.end());
  if (const toml::node* n = table.get("robot")) {
    if (!n->is_table()) {
      errors.push_back({"robot", "expected a table, got " + describe(*n)});
    } else {
      for (FieldError& r : apply(out.robot, *n->as_table(), {}, "", &out.robot_typed)) {
        r.path = "robot." + r.path;
        errors.push_back(std::move(r));
      }
    }
  }
  if (const toml::node* n = table.get("robot_error")) {
    if (!n->is_table()) {
      errors.push_back({"robot_error", "expected a table, got " + describe(*n)});
    } else {
      for (const auto& [k, v] : *n->as_table()) {
        const std::string key(k.str());
        double x = 0.0;
        if (!has_keyword(out.robot, key)) {
          errors.push_back({"robot_error." + key, unknown_name_message(out.robot, key)});
        } else if (!number_of(v, x) || !std::isfinite(x)) {
          errors.push_back({"robot_error." + key, "expected a finite number, got " + describe(v)});
        } else {
          out.robot_error.emplace_back(key, x);
        }
      }
    }
  }
  return errors;
}

}  // namespace veloce::settings
