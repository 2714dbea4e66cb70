#include <veloce/harness/controllers.hpp>

#include <cmath>
#include <limits>
#include <sstream>
#include <string>
#include <vector>

#include <veloce/classical_nmpc.hpp>
#include <veloce/error.hpp>
#include <veloce/ex_fast_nmpc_pd.hpp>
#include <veloce/nlopt_parameterized_nmpc.hpp>
#include <veloce/pd_controller.hpp>
#include <veloce/pd_feedforward.hpp>

#include <veloce/settings/plant_preset.hpp>
#include <veloce/settings/reader.hpp>
#include <veloce/settings/spec.hpp>

#include <veloce/harness/json_writer.hpp>
#include <veloce/harness/settings_io.hpp>

namespace veloce::harness {

namespace {

using settings::Assignments;
using settings::has_keyword;
using settings::TypedKeys;

void check(const std::string& error, const std::string& where) {
  if (!error.empty()) throw InvalidArgument(where + ": " + error);
}

// The reader's first error, named as typed.
void check(const settings::FieldErrors& errors, const std::string& where) {
  check(settings::first_message(errors), where);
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
  if (!has_keyword(s, "period")) return;
  toml::value<double> v(period_s);
  check(settings::assign(s, "period", v), where);
}

// A legacy option (--horizon, --time-budget-us, --algorithm) is the spec assignment
// keyword=value: it reaches the setting of that flat keyword in any kind that has one, and a
// kind without it refuses the option.
template <class Settings>
void apply_option(Settings& s, const HarnessOptions& o, const char* option, const char* keyword,
                  const toml::node& value, TypedKeys& typed) {
  if (!has_keyword(s, keyword)) {
    throw InvalidArgument(std::string(option) + ": the controller " + o.controller_kind + " has no setting " + keyword);
  }
  check(settings::assign(s, keyword, value, &typed), option);
  for (auto& [path, key] : typed) {
    if (key == keyword) key = option;  // a validation message names the option typed
  }
}

// The value of the time_budget_us setting of s (0 when it has none).
template <class Settings>
double time_budget_of(const Settings& s) {
  double us = 0.0;
  for_each_leaf(s, [&](const LeafField& leaf, const auto& member) {
    if constexpr (std::is_same_v<std::decay_t<decltype(member)>, double>) {
      if (leaf.flat == std::string("time_budget_us")) us = member;
    }
  });
  return us;
}

// The value of the first setting of flat keyword torque_limit of s: the output saturation (the
// NMPC's torque bounds are nmpc_torque_limit); NaN when it has none.
template <class Settings>
double torque_limit_of(const Settings& s) {
  double limit = std::numeric_limits<double>::quiet_NaN();
  for_each_leaf(s, [&](const LeafField& leaf, const auto& member) {
    if constexpr (std::is_same_v<std::decay_t<decltype(member)>, double>) {
      if (leaf.flat == std::string("torque_limit") && std::isnan(limit)) limit = member;
    }
  });
  return limit;
}

// Which layer set time_budget_us last: typed lists the paths each layer set, in order, and
// [0, config_end) are the config's, [config_end, options_end) the legacy options', the rest
// the spec's.
std::string time_budget_source(const HarnessOptions& o, const TypedKeys& typed, std::size_t config_end,
                               std::size_t options_end) {
  std::string source = "default";
  for (std::size_t i = 0; i < typed.size(); ++i) {
    const std::string& path = typed[i].first;
    const std::string leaf = path.substr(path.rfind('.') == std::string::npos ? 0 : path.rfind('.') + 1);
    if (leaf != "time_budget_us") continue;
    source = i < config_end ? "--config " + o.config_path : i < options_end ? "--time-budget-us" : "--controller";
  }
  return source;
}

// The settings of a controller: defaults, the period, the kind's, the harness's default time
// budget, the config's, the legacy options, the spec's. The period must stay the loop's.
template <class Settings>
Settings build_settings(const HarnessOptions& o, const toml::table* config_table, const Assignments& spec,
                        TypedKeys& typed, TimeBudget& budget) {
  Settings s;
  const double period_s = o.period_us / 1e6;
  apply_period(s, period_s, "period");
  const ControllerKindInfo* info = find_controller_kind(o.controller_kind);
  if (info != nullptr) check(settings::apply_assignments(s, info->fixed_settings), o.controller_kind);
  // The default budget goes under everything the user types (time_budget.hpp): an explicit
  // value, 0 included, replaces it.
  budget.applies = has_keyword(s, "time_budget_us");
  if (budget.applies) {
    check(settings::assign(s, "time_budget_us", toml::value<double>(default_time_budget_us(o.period_us))),
          "the default time budget");
  }
  if (config_table != nullptr) {
    check(settings::apply(s, *config_table, {"kind", "label", "model"}, "", &typed), "--config " + o.config_path);
  }
  const std::size_t config_end = typed.size();
  if (o.algorithm_given) apply_option(s, o, "--algorithm", "algorithm", toml::value<std::string>(o.algorithm), typed);
  if (o.horizon_given) apply_option(s, o, "--horizon", "horizon", toml::value<int64_t>(o.horizon), typed);
  if (o.time_budget_given) {
    apply_option(s, o, "--time-budget-us", "time_budget_us", toml::value<double>(o.time_budget_us), typed);
  }
  const std::size_t options_end = typed.size();
  check(settings::apply_assignments(s, spec, &typed), "--controller " + o.controller_kind);
  if (budget.applies) {
    budget.us = time_budget_of(s);
    budget.source = time_budget_source(o, typed, config_end, options_end);
  }
  for_each_leaf(s, [&](const LeafField& leaf, const auto& member) {
    if constexpr (std::is_same_v<std::decay_t<decltype(member)>, double>) {
      if (leaf.flat == std::string("period") && member != period_s) {
        throw InvalidArgument("--controller " + o.controller_kind + ": " + leaf.path + " = " + json_number(member) +
                              " s differs from the loop's period (--period-us " + std::to_string(o.period_us) + ")");
      }
    }
  });
  return s;
}

// The parameters of the controller's model: [controller.model] of the config over the
// defaults (validated once, by the Model the controller is built on).
Params controller_params(const toml::table* config_table, const HarnessOptions& o) {
  Params params;
  if (config_table != nullptr) {
    if (const toml::table* m = (*config_table)["model"].as_table()) {
      check(settings::apply(params, *m), "--config " + o.config_path + ": [controller.model]");
    }
  }
  return params;
}

template <class C>
ControllerSetup setup_of(std::unique_ptr<C> c) {
  ControllerSetup setup;
  setup.settings_json = fields_json(c->settings());
  setup.controller = std::move(c);
  return setup;
}

// The settings, validated once: by the controller's constructor. Its message names the C++
// path; the user reads the key typed. model_params: the model's parameters, for the models.
template <class C, class Settings>
ControllerSetup build(const HarnessOptions& o, const toml::table* ct, const Assignments& spec,
                      const Params* model_params) {
  TypedKeys typed;
  TimeBudget budget;
  const Settings s = build_settings<Settings>(o, ct, spec, typed, budget);
  std::unique_ptr<C> c;
  try {
    if constexpr (std::is_constructible_v<C, const Model&, const Settings&>) {
      c = std::make_unique<C>(Model(*model_params), s);  // Model validates the parameters
    } else {
      c = std::make_unique<C>(s);
    }
  } catch (const InvalidArgument& e) {
    const std::string what = e.what();
    if (what.rfind("params: ", 0) == 0) {
      throw InvalidArgument("--config " + o.config_path + ": [controller.model]: " + what.substr(8));
    }
    const std::size_t colon = what.find(": ");  // "exfast settings: cost.horizon must ..."
    const std::string body = colon == std::string::npos ? what : what.substr(colon + 2);
    throw InvalidArgument("--controller " + o.controller_kind + ": " + settings::name_as_typed(body, s, typed));
  }
  ControllerSetup setup = setup_of(std::move(c));
  setup.time_budget = budget;
  setup.torque_limit = torque_limit_of(s);
  if (model_params != nullptr) setup.model_json = fields_json(*model_params);
  return setup;
}

// The time-scaling governor's settings (nullopt: off): on with --time-scaling or a
// [time_scaling] table (unless it says enabled = false); the defaults, the controller's
// torque_limit, the table's fields; validated here, so that a bad one is refused before the run.
void time_scaling_settings(const toml::table& config, const HarnessOptions& o, RunSetup& run) {
  const std::string where = "--config " + o.config_path + ": [time_scaling]";
  const toml::node* node = config.get("time_scaling");
  if (node != nullptr && !node->is_table()) throw InvalidArgument(where + ": expected a table");
  const toml::table* table = node != nullptr ? node->as_table() : nullptr;
  bool enabled = o.time_scaling;
  if (table != nullptr) {
    bool table_enabled = true;
    if (const toml::node* e = table->get("enabled")) {
      if (!e->is_boolean()) throw InvalidArgument(where + ": enabled: expected true or false");
      table_enabled = e->as_boolean()->get();
    }
    enabled |= table_enabled;
  }
  if (!enabled) return;
  if (o.controller == ControllerKind::kNone) {
    throw InvalidArgument(std::string(o.time_scaling ? "--time-scaling" : where) +
                          ": the time-scaling governor needs a controller on the plant; the baseline (none) has neither");
  }
  TimeScalingSettings s;
  run.time_scaling_torque_limit_source = "default";
  if (std::isfinite(run.controller.torque_limit)) {
    s.torque_limit = run.controller.torque_limit;
    run.time_scaling_torque_limit_source = "controller";
  }
  if (table != nullptr) {
    TypedKeys typed;
    check(settings::apply(s, *table, {"enabled"}, "", &typed), where);
    for (const auto& [path, key] : typed) {
      if (path == "torque_limit") run.time_scaling_torque_limit_source = "--config " + o.config_path;
    }
    check(settings::name_as_typed(s.validation_error(), s, typed), where);
  } else {
    check(s.validation_error(), "time scaling");
  }
  run.time_scaling = s;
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
  Assignments spec = settings::parse_assignments(o.controller_settings);
  settings::take_assignment(spec, "label");  // names the controller in the Python tables; the harness runs one
  if (o.controller == ControllerKind::kPd && ct != nullptr && ct->contains("model")) {
    throw InvalidArgument(where + ": pd has no model (it is model-free)");
  }
  const Params model = controller_params(ct, o);
  switch (o.controller) {
    case ControllerKind::kNone: {
      if (!spec.items.empty() || !spec.errors.empty() || o.horizon_given || o.time_budget_given || o.algorithm_given) {
        throw InvalidArgument("--controller none: the baseline has no settings");
      }
      run.controller.controller = std::make_unique<NullController>();
      run.controller.uses_plant = false;
      run.controller.settings_json = R"json({"description":"empty controller: zero torque, no plant (the OS floor)"})json";
      break;
    }
    case ControllerKind::kPd:
      run.controller = build<PdController, PdSettings>(o, ct, spec, nullptr);
      break;
    case ControllerKind::kPdFeedforward:
      run.controller = build<PdFeedforwardController, PdFeedforwardSettings>(o, ct, spec, &model);
      break;
    case ControllerKind::kExFast:
      run.controller = build<ExFastNmpcPd, ExFastNmpcPdSettings>(o, ct, spec, &model);
      break;
    case ControllerKind::kNlopt:
      run.controller = build<NloptParameterizedNmpc, NloptParameterizedNmpcSettings>(o, ct, spec, &model);
      break;
    case ControllerKind::kClassical:
      run.controller = build<ClassicalNmpc, ClassicalNmpcSettings>(o, ct, spec, &model);
      break;
  }

  // The plant: [plant] of the config (PlantOptions fields; ideal / realistic + seed as in
  // veloce_rt.config.PlantSpec), then --payload; the period is the loop's.
  PlantOptions& p = run.plant_options;
  if (const toml::table* pt = config["plant"].as_table()) {
    const std::string pw = where + ": [plant]";
    for (const char* unsupported : {"robot", "robot_error"}) {
      if (pt->contains(unsupported)) {
        throw InvalidArgument(pw + ": " + unsupported + " is not supported by the harness (it runs the nominal robot)");
      }
    }
    settings::PlantTable table;  // the preset, then the PlantOptions fields (as veloce_rt.config.PlantSpec)
    check(settings::read_plant_table(*pt, table), pw);
    p = table.options;
  }
  if (o.payload_given) p.payload_mass = o.payload_kg;
  p.period = period_s;
  // Built once here (its constructor validates the parameters and options once); the run
  // steps this plant.
  run.plant = std::make_unique<Plant>(run.plant_params, p);
  // The drawn robot without the payload, as true_robot_params() gives it (the draw leaves the
  // payload mass alone; the plant's model carries the payload on top).
  Params true_params = run.plant->model().params();
  true_params.payload_mass = run.plant_params.payload_mass;
  std::ostringstream plant;
  JsonWriter w(plant, 0);
  w.begin_object().field("model", "reference robot of docs/model.md").key("options");
  write_fields(w, p);
  w.key("true_params");
  write_fields(w, true_params);
  w.end_object();
  run.plant_json = plant.str();
  time_scaling_settings(config, o, run);
  return run;
}

}  // namespace veloce::harness
