#include <veloce/harness/controllers.hpp>

#include <sstream>
#include <string>
#include <vector>

#include <veloce/classical_nmpc.hpp>
#include <veloce/error.hpp>
#include <veloce/ex_fast_nmpc_pd.hpp>
#include <veloce/nlopt_parameterized_nmpc.hpp>
#include <veloce/pd_controller.hpp>
#include <veloce/pd_feedforward.hpp>

#include <veloce/harness/json_writer.hpp>
#include <veloce/harness/settings_io.hpp>

namespace veloce::harness {

std::vector<std::string> split_assignments(const std::string& text) {
  std::vector<std::string> parts;
  std::string cur;
  int depth = 0;
  char quote = 0;
  for (char c : text) {
    if (quote != 0) {
      if (c == quote) quote = 0;
    } else if (c == '"' || c == '\'') {
      quote = c;
    } else if (c == '[' || c == '{' || c == '(') {
      ++depth;
    } else if (c == ']' || c == '}' || c == ')') {
      --depth;
    }
    if (c == ',' && depth == 0 && quote == 0) {
      parts.push_back(cur);
      cur.clear();
    } else {
      cur += c;
    }
  }
  parts.push_back(cur);
  std::vector<std::string> out;
  for (std::string& p : parts) {
    const std::size_t b = p.find_first_not_of(" \t");
    if (b == std::string::npos) continue;
    const std::size_t e = p.find_last_not_of(" \t");
    out.push_back(p.substr(b, e - b + 1));
  }
  return out;
}

namespace {

void check(const std::string& error, const std::string& where) {
  if (!error.empty()) throw InvalidArgument(where + ": " + error);
}

// The parsed --config file (an empty table when none is given).
toml::table read_config(const std::string& path) {
  if (path.empty()) return {};
  try {
    return toml::parse_file(path);
  } catch (const toml::parse_error& e) {
    std::ostringstream msg;
    msg << "--config " << path << ": " << e.description() << " (line " << e.source().begin.line << ")";
    throw InvalidArgument(msg.str());
  }
}

// The table of the controller's settings in the config: [controller] (its kind must be ours),
// or [KIND.settings] of a tuned file; nullptr when the file has none for this kind.
const toml::table* controller_table(const toml::table& config, const HarnessOptions& o) {
  const std::string where = "--config " + o.config_path;
  if (config.contains("controllers")) {
    throw InvalidArgument(where + ": [[controllers]] lists several controllers; the harness runs one: "
                          "give a [controller] table");
  }
  if (const toml::table* t = config["controller"].as_table()) {
    const std::string kind = t->contains("kind") ? (*t)["kind"].value_or(std::string("?")) : std::string("exfast");
    const ControllerKindInfo* info = find_controller_kind(kind);
    if (info == nullptr) {
      throw InvalidArgument(where + ": [controller] kind '" + kind + "' is unknown; expected one of " +
                            controller_kind_list());
    }
    if (info->name != o.controller_kind) {
      throw InvalidArgument(where + ": [controller] is a " + info->name + ", --controller a " + o.controller_kind);
    }
    return t;
  }
  if (const toml::table* t = config[o.controller_kind]["settings"].as_table()) return t;
  return nullptr;
}

template <class Settings>
void apply_period(Settings& s, double period_s, const std::string& where) {
  bool has_period = false;
  for_each_leaf(s, [&has_period](const LeafField& leaf, const auto&) { has_period |= leaf.flat == "period"; });
  if (!has_period) return;
  toml::value<double> v(period_s);
  check(assign_setting(s, "period", v), where);
}

// The settings of a controller: defaults, the period, the kind's, the config's, the legacy
// options, the spec's. The period must stay the loop's.
template <class Settings>
Settings build_settings(const HarnessOptions& o, const toml::table* config_table, bool takes_horizon,
                        bool takes_budget, TypedKeys& typed) {
  Settings s;
  const double period_s = o.period_us / 1e6;
  apply_period(s, period_s, "period");
  const ControllerKindInfo* info = find_controller_kind(o.controller_kind);
  if (info != nullptr) check(apply_assignments(s, info->fixed_settings), o.controller_kind);
  if (config_table != nullptr) {
    check(apply_table(s, *config_table, {"kind", "label", "model"}, "", &typed), "--config " + o.config_path);
  }
  if (o.algorithm_given) check(assign_setting(s, "solver.algorithm", toml::value<std::string>(o.algorithm), &typed), "--algorithm");
  if (o.horizon_given && takes_horizon) check(assign_setting(s, "cost.horizon", toml::value<int64_t>(o.horizon), &typed), "--horizon");
  if (o.time_budget_given && takes_budget) {
    check(assign_setting(s, "solver.time_budget_us", toml::value<double>(o.time_budget_us), &typed),
          "--time-budget-us");
  }
  check(apply_assignments(s, o.controller_settings, &typed), "--controller " + o.controller_kind);
  for_each_leaf(s, [&](const LeafField& leaf, const auto& member) {
    if constexpr (std::is_same_v<std::decay_t<decltype(member)>, double>) {
      if (leaf.flat == "period" && member != period_s) {
        throw InvalidArgument("--controller " + o.controller_kind + ": " + leaf.path + " = " + json_number(member) +
                              " s differs from the loop's period (--period-us " + std::to_string(o.period_us) + ")");
      }
    }
  });
  return s;
}

Model controller_model(const toml::table* config_table, const HarnessOptions& o) {
  Params params;
  if (config_table != nullptr) {
    if (const toml::table* m = (*config_table)["model"].as_table()) {
      check(apply_table(params, *m), "--config " + o.config_path + ": [controller.model]");
    }
  }
  return Model(params);  // validates
}

template <class C>
ControllerSetup setup_of(std::unique_ptr<C> c);

// The settings, validated once: by the controller's constructor. Its message names the C++
// path; the user reads the key typed.
template <class C, class Settings, class... Model_>
ControllerSetup build(const HarnessOptions& o, const toml::table* ct, bool takes_horizon, bool takes_budget,
                      const Model_&... model) {
  TypedKeys typed;
  const Settings s = build_settings<Settings>(o, ct, takes_horizon, takes_budget, typed);
  std::unique_ptr<C> c;
  try {
    c = std::make_unique<C>(model..., s);
  } catch (const InvalidArgument& e) {
    const std::string what = e.what();
    const std::size_t colon = what.find(": ");  // "exfast settings: cost.horizon must ..."
    const std::string body = colon == std::string::npos ? what : what.substr(colon + 2);
    throw InvalidArgument("--controller " + o.controller_kind + ": " + name_as_typed(body, s, typed));
  }
  return setup_of(std::move(c));
}

template <class C>
ControllerSetup setup_of(std::unique_ptr<C> c) {
  ControllerSetup setup;
  setup.settings_json = fields_json(c->settings());
  setup.controller = std::move(c);
  return setup;
}

}  // namespace

RunSetup make_run_setup(const HarnessOptions& options) {
  const toml::table config = read_config(options.config_path);
  const std::string where = "--config " + options.config_path;
  // Without --controller, the kind of the config's [controller] table.
  HarnessOptions o = options;
  if (!o.controller_given) {
    if (const toml::table* t = config["controller"].as_table()) {
      const std::string kind = (*t)["kind"].value_or(std::string("exfast"));
      if (const ControllerKindInfo* info = find_controller_kind(kind)) {
        o.controller = info->kind;
        o.controller_kind = info->name;
      }
    }
  }
  const toml::table* ct = o.config_path.empty() ? nullptr : controller_table(config, o);
  if (!o.config_path.empty() && ct == nullptr && o.controller != ControllerKind::kNone) {
    throw InvalidArgument(where + ": no [controller] table and no [" + o.controller_kind + ".settings] table");
  }
  RunSetup run;
  run.kind = o.controller;
  run.kind_name = o.controller_kind;
  const double period_s = o.period_us / 1e6;
  switch (o.controller) {
    case ControllerKind::kNone: {
      run.controller.controller = std::make_unique<NullController>();
      run.controller.uses_plant = false;
      run.controller.settings_json = R"json({"description":"empty controller: zero torque, no plant (the OS floor)"})json";
      break;
    }
    case ControllerKind::kPd:
      if (ct != nullptr && ct->contains("model")) throw InvalidArgument(where + ": pd has no model (it is model-free)");
      run.controller = build<PdController, PdSettings>(o, ct, false, false);
      break;
    case ControllerKind::kPdFeedforward:
      run.controller = build<PdFeedforwardController, PdFeedforwardSettings>(o, ct, false, false, controller_model(ct, o));
      break;
    case ControllerKind::kExFast:
      run.controller = build<ExFastNmpcPd, ExFastNmpcPdSettings>(o, ct, true, true, controller_model(ct, o));
      break;
    case ControllerKind::kNlopt:
      run.controller = build<NloptParameterizedNmpc, NloptParameterizedNmpcSettings>(o, ct, true, false,
                                                                                     controller_model(ct, o));
      break;
    case ControllerKind::kClassical:
      run.controller = build<ClassicalNmpc, ClassicalNmpcSettings>(o, ct, false, false, controller_model(ct, o));
      break;
  }

  // The plant: [plant] of the config (PlantOptions fields; ideal / realistic + seed as in
  // veloce_rt.config.PlantSpec), then --payload; the period is the loop's.
  PlantOptions& p = run.plant_options;
  if (const toml::table* pt = config["plant"].as_table()) {
    const std::string pw = where + ": [plant]";
    const bool ideal = (*pt)["ideal"].value_or(false), realistic = (*pt)["realistic"].value_or(false);
    if (ideal && realistic) throw InvalidArgument(pw + ": ideal and realistic exclude each other");
    if (ideal) p = PlantOptions::ideal();
    if (realistic) p = PlantOptions::realistic();
    for (const char* unsupported : {"robot", "robot_error"}) {
      if (pt->contains(unsupported)) {
        throw InvalidArgument(pw + ": " + unsupported + " is not supported by the harness (it runs the nominal robot)");
      }
    }
    check(apply_table(p, *pt, {"ideal", "realistic", "label"}), pw);
  }
  if (o.payload_given) p.payload_mass = o.payload_kg;
  p.period = period_s;
  const Params true_params = true_robot_params(run.plant_params, p);  // validates the options
  std::ostringstream plant;
  JsonWriter w(plant, 0);
  w.begin_object().field("model", "reference robot of docs/model.md").key("options");
  write_fields(w, p);
  w.key("true_params");
  write_fields(w, true_params);
  w.end_object();
  run.plant_json = plant.str();
  return run;
}

ControllerSetup make_controller(ControllerKind kind, const Model& model, double period_s,
                                const std::string& algorithm, int horizon, double time_budget_us) {
  switch (kind) {
    case ControllerKind::kNone: {
      ControllerSetup setup;
      setup.controller = std::make_unique<NullController>();
      setup.uses_plant = false;
      setup.settings_json = R"json({"description":"empty controller: zero torque, no plant (the OS floor)"})json";
      return setup;
    }
    case ControllerKind::kPd:
      return setup_of(std::make_unique<PdController>());
    case ControllerKind::kPdFeedforward:
      return setup_of(std::make_unique<PdFeedforwardController>(model));
    case ControllerKind::kExFast: {
      ExFastNmpcPdSettings s;
      s.period = period_s;
      s.cost.horizon = horizon;
      s.solver.time_budget_us = time_budget_us;
      return setup_of(std::make_unique<ExFastNmpcPd>(model, s));
    }
    case ControllerKind::kNlopt: {
      NloptParameterizedNmpcSettings s;
      s.period = period_s;
      s.solver.algorithm = algorithm;
      s.cost.horizon = horizon;
      return setup_of(std::make_unique<NloptParameterizedNmpc>(model, s));
    }
    case ControllerKind::kClassical: {
      ClassicalNmpcSettings s;
      s.period = period_s;
      s.solver.algorithm = algorithm;
      return setup_of(std::make_unique<ClassicalNmpc>(model, s));
    }
  }
  throw InvalidArgument("controller: unknown kind");
}

}  // namespace veloce::harness
