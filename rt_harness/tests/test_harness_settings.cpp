// The harness's settings input (spec and TOML) and its report come from the field lists
// (veloce/field_list.hpp) through generic code: a field added to a list shows up in all of
// them with no other edit. Proven here on a test-only struct visited by the same templates
// the harness uses for the controllers, and on the real controllers.

#include <gtest/gtest.h>

#include <fstream>
#include <sstream>
#include <string>

#include <veloce/classical_nmpc.hpp>
#include <veloce/error.hpp>
#include <veloce/ex_fast_nmpc_pd.hpp>
#include <veloce/nlopt_parameterized_nmpc.hpp>
#include <veloce/pd_controller.hpp>
#include <veloce/pd_feedforward.hpp>
#include <veloce/plant.hpp>

#include <veloce/harness/controllers.hpp>
#include <veloce/harness/options.hpp>
#include <veloce/harness/settings_io.hpp>
#include <veloce/settings/reader.hpp>
#include <veloce/settings/spec.hpp>

namespace vh = veloce::harness;
namespace vs = veloce::settings;

namespace test_only {

enum class Mode { kFast, kSlow };
constexpr std::array<veloce::EnumName<Mode>, 2> enum_names(Mode) {
  return {{{"fast", Mode::kFast}, {"slow", Mode::kSlow}}};
}

struct Inner {
  double gain = 1.5;
  int steps = 3;
};
template <class S, class V, veloce::field_list_for<S, Inner> = 0>
void visit_fields(S& s, V&& v) {
  v("gain", s.gain, veloce::field_doc("a gain [-]").flat_name("inner_gain"));
  v("steps", s.steps, veloce::field_doc("a count"));
}

// A settings struct that exists only in this test: the one list below is all it declares.
struct Toy {
  Inner inner;
  bool enabled = true;
  Mode mode = Mode::kFast;
  veloce::Vec4 weights = veloce::Vec4::Constant(2.0);
  double limit = std::numeric_limits<double>::infinity();
  double added_later = 0.25;  // "a field added to the struct"
};
template <class S, class V, veloce::field_list_for<S, Toy> = 0>
void visit_fields(S& s, V&& v) {
  v("inner", s.inner, veloce::field_doc("nested"));
  v("enabled", s.enabled, veloce::field_doc("on or off").flat_name("toy"));
  v("mode", s.mode, veloce::field_doc("'fast' or 'slow'"));
  v("weights", s.weights, veloce::field_doc("scalar or (4,)"));
  v("limit", s.limit, veloce::field_doc("inf: none").allow_infinity());
  v("added_later", s.added_later, veloce::field_doc("the field the test adds [s]"));
}

}  // namespace test_only

TEST(HarnessSettings, AFieldOfTheListIsInTheReportJson) {
  const std::string json = vh::fields_json(test_only::Toy{});
  EXPECT_EQ(json,
            R"({"inner":{"gain":1.5,"steps":3},"enabled":true,"mode":"fast","weights":[2, 2, 2, 2],)"
            R"("limit":null,"added_later":0.25})");
}

TEST(HarnessSettings, AFieldOfTheListIsSetBySpecFlatOrByPath) {
  test_only::Toy t;
  EXPECT_EQ(vs::first_message(vs::apply_assignments(t, "added_later=0.5,inner_gain=2,inner.steps=7,toy=false,mode=slow,weights=1")), "");
  EXPECT_DOUBLE_EQ(t.added_later, 0.5);
  EXPECT_DOUBLE_EQ(t.inner.gain, 2.0);
  EXPECT_EQ(t.inner.steps, 7);
  EXPECT_FALSE(t.enabled);
  EXPECT_EQ(t.mode, test_only::Mode::kSlow);
  EXPECT_EQ(t.weights, veloce::Vec4::Constant(1.0));
  EXPECT_EQ(vs::first_message(vs::apply_assignments(t, "weights=[1, 2, 3, 4],limit=inf,toy=true")), "");
  EXPECT_EQ(t.weights, veloce::Vec4(1, 2, 3, 4));
  EXPECT_TRUE(std::isinf(t.limit));
  EXPECT_TRUE(t.enabled);
  // As in the Python CLI: a top-level field by its flat keyword only, a nested one also by
  // its dotted path; a nested struct's name takes a table; the last of two values counts.
  EXPECT_NE(vs::first_message(vs::apply_assignments(t, "enabled=false")), "");
  EXPECT_EQ(vs::first_message(vs::apply_assignments(t, "inner={gain=4.0, steps=5},inner_gain=3,inner_gain=6")), "");
  EXPECT_DOUBLE_EQ(t.inner.gain, 6.0);
  EXPECT_EQ(t.inner.steps, 5);
  // No "none" or "inf" word: Python's None is inf, and a string is not a number.
  EXPECT_NE(vs::first_message(vs::apply_assignments(t, "limit=none")), "");
  EXPECT_NE(vs::first_message(vs::apply_assignments(t, "limit='inf'")), "");
}

TEST(HarnessSettings, AFieldOfTheListIsSetByTomlFlatOrBySubTable) {
  test_only::Toy t;
  const toml::table config = toml::parse("added_later = 3.0\nmode = 'slow'\n[inner]\nsteps = 9\n");
  EXPECT_EQ(vs::first_message(vs::apply(t, config)), "");
  EXPECT_DOUBLE_EQ(t.added_later, 3.0);
  EXPECT_EQ(t.inner.steps, 9);
  EXPECT_EQ(t.mode, test_only::Mode::kSlow);
}

TEST(HarnessSettings, BadInputNamesTheKeyAsTyped) {
  test_only::Toy t;
  EXPECT_EQ(vs::first_message(vs::apply_assignments(t, "added_later=x")), "added_later: expected a number, got 'x'");
  EXPECT_EQ(vs::first_message(vs::apply_assignments(t, "inner.steps=2.5")), "inner.steps: expected a whole number, got 2.5");
  EXPECT_EQ(vs::first_message(vs::apply_assignments(t, "mode=medium")), "mode: expected one of 'fast' or 'slow', got 'medium'");
  EXPECT_EQ(vs::first_message(vs::apply_assignments(t, "weights=[1, 2]")), "weights: expected a number or an array of 4 numbers, got [1, 2]");
  EXPECT_EQ(vs::first_message(vs::apply_assignments(t, "added_later=inf")), "added_later: expected a finite number, got inf");
  const std::string unknown = vs::first_message(vs::apply_assignments(t, "bogus=1"));
  EXPECT_NE(unknown.find("unknown name 'bogus'"), std::string::npos) << unknown;
  EXPECT_NE(unknown.find("added_later"), std::string::npos) << unknown;  // lists the new field
  EXPECT_EQ(vs::first_message(vs::apply_assignments(t, "novalue")), "'novalue': expected NAME=VALUE");
}

TEST(HarnessSettings, FlatKeywordsReachTheirFields) {
  veloce::ExFastNmpcPdSettings s;
  EXPECT_EQ(vs::first_message(vs::apply_assignments(s, "period=2e-4,lambda_=100,observer=false,nmpc=false")), "");
  EXPECT_DOUBLE_EQ(s.period, 2e-4);  // T_e: one setting
  EXPECT_DOUBLE_EQ(s.parameterization.lambda, 100.0);
  EXPECT_FALSE(s.observer.enabled);
  EXPECT_FALSE(s.nmpc_enabled);
}

namespace {

// The JSON text of member `key` of the object `json` (compact, as fields_json writes it), or
// "" when the object has no such member at its top level.
std::string member_of(const std::string& json, const std::string& key) {
  int depth = 0;
  bool in_string = false;
  std::string current;  // the last string read at depth 1
  for (std::size_t i = 0; i < json.size(); ++i) {
    const char c = json[i];
    if (in_string) {
      if (c == '\\') {
        ++i;
      } else if (c == '"') {
        in_string = false;
      } else if (depth == 1) {
        current += c;
      }
      continue;
    }
    if (c == '"') {
      in_string = true;
      current.clear();
    } else if (c == '{' || c == '[') {
      ++depth;
    } else if (c == '}' || c == ']') {
      --depth;
    } else if (c == ':' && depth == 1 && current == key) {
      // The value: up to the comma or brace that closes it at this depth.
      std::size_t j = i + 1;
      int d = 0;
      bool str = false;
      for (; j < json.size(); ++j) {
        const char e = json[j];
        if (str) {
          if (e == '\\') ++j;
          else if (e == '"') str = false;
        } else if (e == '"') {
          str = true;
        } else if (e == '{' || e == '[') {
          ++d;
        } else if (e == '}' || e == ']') {
          if (d == 0) break;
          --d;
        } else if (e == ',' && d == 0) {
          break;
        }
      }
      return json.substr(i + 1, j - i - 1);
    }
  }
  return {};
}

// The JSON of one value, as the report writes it.
template <class T>
std::string value_json(const T& v) {
  std::ostringstream out;
  vh::JsonWriter w(out, 0);
  vh::detail::JsonFieldWriter{w}.write(v);
  return out.str();
}

// Every leaf of s is in fields_json(s) at its C++ path, with its value.
template <class S>
int expect_every_leaf_at_its_path(const S& s) {
  const std::string json = vh::fields_json(s);
  int leaves = 0;
  veloce::for_each_leaf(s, [&](const veloce::LeafField& leaf, const auto& member) {
    ++leaves;
    std::string node = json, path = leaf.path;
    for (std::size_t dot; (dot = path.find('.')) != std::string::npos; path = path.substr(dot + 1)) {
      node = member_of(node, path.substr(0, dot));
    }
    EXPECT_EQ(member_of(node, path), value_json(member)) << leaf.path;
  });
  return leaves;
}

}  // namespace

TEST(HarnessSettings, TheJsonWalkerFindsMembersAtTheirDepthOnly) {
  const std::string json = R"({"a":{"max_iterations":3,"b":[1, 2]},"max_iterations":7,"s":"x,}"})";
  EXPECT_EQ(member_of(json, "max_iterations"), "7");
  EXPECT_EQ(member_of(member_of(json, "a"), "max_iterations"), "3");
  EXPECT_EQ(member_of(member_of(json, "a"), "b"), "[1, 2]");
  EXPECT_EQ(member_of(json, "s"), "\"x,}\"");
  EXPECT_EQ(member_of(json, "b"), "");
}

TEST(HarnessSettings, TheReportHasEveryFieldOfTheControllerSettings) {
  // diagonal_scaling was missing from the hand-written report; the list has it. Each leaf is
  // looked up at its path (solver.max_iterations, forward_kinematics.max_iterations, ...), so
  // a dropped field is caught even when its name appears elsewhere.
  EXPECT_EQ(member_of(member_of(vh::fields_json(veloce::ExFastNmpcPdSettings{}), "solver"), "diagonal_scaling"), "true");
  EXPECT_GT(expect_every_leaf_at_its_path(veloce::ExFastNmpcPdSettings{}), 40);
  expect_every_leaf_at_its_path(veloce::NloptParameterizedNmpcSettings{});
  expect_every_leaf_at_its_path(veloce::ClassicalNmpcSettings{});
  expect_every_leaf_at_its_path(veloce::PdSettings{});
  expect_every_leaf_at_its_path(veloce::PdFeedforwardSettings{});
  expect_every_leaf_at_its_path(veloce::PlantOptions::realistic());
  expect_every_leaf_at_its_path(veloce::Params{});
  const std::string plant = vh::fields_json(veloce::PlantOptions{});
  EXPECT_EQ(member_of(plant, "coulomb_friction"), "[0.02, 0.02, 0.02, 0.02]");
  EXPECT_NE(member_of(plant, "stribeck_friction"), "");
}

TEST(HarnessSettings, TheRunSetupBuildsAnyKindFromTheSpec) {
  vh::HarnessOptions o;
  o.controller = vh::ControllerKind::kExFast;
  o.controller_kind = "pd_observer";
  o.controller_settings = "horizon=3,solver.diagonal_scaling=false";
  const vh::RunSetup run = vh::make_run_setup(o);
  const auto* c = dynamic_cast<const veloce::ExFastNmpcPd*>(run.controller.controller.get());
  ASSERT_NE(c, nullptr);
  EXPECT_FALSE(c->settings().nmpc_enabled);  // the kind's fixed setting
  EXPECT_EQ(c->settings().cost.horizon, 3);
  EXPECT_FALSE(c->settings().solver.diagonal_scaling);
  EXPECT_NE(run.controller.settings_json.find("\"nmpc_enabled\":false"), std::string::npos);
  EXPECT_NE(run.plant_json.find("\"viscous_friction\""), std::string::npos);
}

TEST(HarnessSettings, ValidationMessagesNameTheKeyTyped) {
  vh::HarnessOptions o;
  o.controller_settings = "horizon=0";
  try {
    vh::make_run_setup(o);
    FAIL() << "no error";
  } catch (const veloce::InvalidArgument& e) {
    EXPECT_STREQ(e.what(), "--controller exfast: horizon must lie in [1, 64], got 0");
  }
  o.controller_settings = "period=0.001";
  EXPECT_THROW(vh::make_run_setup(o), veloce::InvalidArgument);  // not the loop's period
}

TEST(HarnessSettings, EveryKindOfThePythonCliIsKnown) {
  for (const char* kind : {"none", "pd", "pd_ff", "exfast", "exfast_ff", "pd_observer", "nlopt", "classical",
                           "ablation", "pd-observer", "Ex-Fast"}) {
    EXPECT_NE(vh::find_controller_kind(kind), nullptr) << kind;
  }
  EXPECT_EQ(vh::find_controller_kind("mpc"), nullptr);
}

TEST(HarnessSettings, WithoutControllerTheConfigNamesTheKind) {
  const std::string path = ::testing::TempDir() + "harness_settings_kind.toml";
  {
    std::ofstream f(path);
    f << "[controller]\nkind = 'pd_observer'\nhorizon = 2\n[plant]\nideal = true\n";
  }
  vh::HarnessOptions o;
  o.config_path = path;
  const vh::RunSetup run = vh::make_run_setup(o);
  EXPECT_EQ(run.kind_name, "pd_observer");
  const auto* c = dynamic_cast<const veloce::ExFastNmpcPd*>(run.controller.controller.get());
  ASSERT_NE(c, nullptr);
  EXPECT_FALSE(c->settings().nmpc_enabled);
  EXPECT_EQ(c->settings().cost.horizon, 2);
  EXPECT_EQ(run.plant_options.encoder_counts_per_rev, 0);  // PlantOptions::ideal()
  o.controller_given = true;  // --controller exfast given: the config's pd_observer conflicts
  EXPECT_THROW(vh::make_run_setup(o), veloce::InvalidArgument);
}

namespace {

vh::HarnessOptions kind(const char* name) {
  vh::HarnessOptions o;
  const vh::ControllerKindInfo* info = vh::find_controller_kind(name);
  o.controller = info->kind;
  o.controller_kind = info->name;
  o.controller_given = true;
  return o;
}

std::string error_of(const vh::HarnessOptions& o) {
  try {
    vh::make_run_setup(o);
  } catch (const veloce::InvalidArgument& e) {
    return e.what();
  }
  return {};
}

}  // namespace

TEST(HarnessSettings, LegacyOptionsAreTheSpecAssignmentOfTheirKeyword) {
  vh::HarnessOptions o = kind("classical");
  o.horizon = 3;
  o.horizon_given = true;  // was ignored for classical (the report said 1)
  const vh::RunSetup run = vh::make_run_setup(o);
  const auto* c = dynamic_cast<const veloce::ClassicalNmpc*>(run.controller.controller.get());
  ASSERT_NE(c, nullptr);
  EXPECT_EQ(c->settings().cost.horizon, 3);
  EXPECT_EQ(member_of(member_of(run.controller.settings_json, "cost"), "horizon"), "3");

  o = kind("pd");
  o.horizon_given = true;
  EXPECT_EQ(error_of(o), "--horizon: the controller pd has no setting horizon");
  o = kind("pd");
  o.time_budget_us = 5;
  o.time_budget_given = true;
  EXPECT_EQ(error_of(o), "--time-budget-us: the controller pd has no setting time_budget_us");
  o = kind("nlopt");
  o.time_budget_given = true;
  EXPECT_EQ(error_of(o), "--time-budget-us: the controller nlopt has no setting time_budget_us");
  o = kind("exfast");
  o.algorithm_given = true;
  EXPECT_EQ(error_of(o), "--algorithm: the controller exfast has no setting algorithm");
  // The range is the setting's own (NmpcCostSettings, FastGradientSettings), named as typed.
  o = kind("exfast");
  o.horizon = 65;
  o.horizon_given = true;
  EXPECT_EQ(error_of(o), "--controller exfast: --horizon must lie in [1, 64], got 65");
  o = kind("exfast");
  o.time_budget_us = -1;
  o.time_budget_given = true;
  EXPECT_EQ(error_of(o).rfind("--controller exfast: --time-budget-us must be >= 0", 0), 0u) << error_of(o);
  o = kind("exfast");
  o.time_budget_us = 5;
  o.time_budget_given = true;
  o.controller_settings = "horizon=4";
  const vh::RunSetup budget = vh::make_run_setup(o);
  const auto* e = dynamic_cast<const veloce::ExFastNmpcPd*>(budget.controller.controller.get());
  ASSERT_NE(e, nullptr);
  EXPECT_DOUBLE_EQ(e->settings().solver.time_budget_us, 5.0);
  EXPECT_EQ(e->settings().cost.horizon, 4);
  o = kind("none");
  o.horizon_given = true;
  EXPECT_NE(error_of(o), "");
}

TEST(HarnessSettings, TheControllerModelIsInTheSetup) {
  const std::string path = ::testing::TempDir() + "harness_settings_model.toml";
  {
    std::ofstream f(path);
    f << "[controller]\nkind = 'exfast'\n[controller.model]\nplate_mass = 2.5\n";
  }
  vh::HarnessOptions o;
  o.config_path = path;
  const vh::RunSetup run = vh::make_run_setup(o);
  EXPECT_EQ(member_of(run.controller.model_json, "plate_mass"), "2.5");
  veloce::Params p;
  p.plate_mass = 2.5;
  EXPECT_EQ(run.controller.model_json, vh::fields_json(p));  // every parameter, from the list
  const auto* c = dynamic_cast<const veloce::ExFastNmpcPd*>(run.controller.controller.get());
  ASSERT_NE(c, nullptr);
  EXPECT_DOUBLE_EQ(c->model().params().plate_mass, 2.5);
  EXPECT_EQ(vh::make_run_setup(kind("pd")).controller.model_json, "");  // model-free
  EXPECT_EQ(vh::make_run_setup(kind("classical")).controller.model_json, vh::fields_json(veloce::Params{}));
}

TEST(HarnessSettings, ARunSetupValidatesEachStructOnce) {
  for (const char* k : {"pd", "pd_ff", "exfast", "nlopt", "classical"}) {
    const std::uint64_t before = veloce::settings_validations();
    const vh::RunSetup run = vh::make_run_setup(kind(k));
    // The controller's settings, the parameters of its model (not pd's: model-free), the
    // plant's options and its robot's parameters: once each (the plant is built once, here;
    // run_harness steps this one).
    const std::uint64_t model = std::string(k) == "pd" ? 0 : 1;
    EXPECT_EQ(veloce::settings_validations() - before, 3u + model) << k;
    EXPECT_NE(run.plant, nullptr) << k;
  }
}
