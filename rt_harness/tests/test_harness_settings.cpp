// The harness's settings input (spec and TOML) and its report come from the field lists
// (veloce/field_list.hpp) through generic code: a field added to a list shows up in all of
// them with no other edit. Proven here on a test-only struct visited by the same templates
// the harness uses for the controllers, and on the real controllers.

#include <gtest/gtest.h>

#include <fstream>
#include <string>

#include <veloce/error.hpp>
#include <veloce/ex_fast_nmpc_pd.hpp>
#include <veloce/plant.hpp>

#include <veloce/harness/controllers.hpp>
#include <veloce/harness/options.hpp>
#include <veloce/harness/settings_io.hpp>

namespace vh = veloce::harness;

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
  EXPECT_EQ(vh::apply_assignments(t, "added_later=0.5,inner_gain=2,inner.steps=7,toy=false,mode=slow,weights=1"), "");
  EXPECT_DOUBLE_EQ(t.added_later, 0.5);
  EXPECT_DOUBLE_EQ(t.inner.gain, 2.0);
  EXPECT_EQ(t.inner.steps, 7);
  EXPECT_FALSE(t.enabled);
  EXPECT_EQ(t.mode, test_only::Mode::kSlow);
  EXPECT_EQ(t.weights, veloce::Vec4::Constant(1.0));
  EXPECT_EQ(vh::apply_assignments(t, "weights=[1, 2, 3, 4],limit=inf,enabled=true"), "");
  EXPECT_EQ(t.weights, veloce::Vec4(1, 2, 3, 4));
  EXPECT_TRUE(std::isinf(t.limit));
  EXPECT_TRUE(t.enabled);
}

TEST(HarnessSettings, AFieldOfTheListIsSetByTomlFlatOrBySubTable) {
  test_only::Toy t;
  const toml::table config = toml::parse("added_later = 3.0\nmode = 'slow'\n[inner]\nsteps = 9\n");
  EXPECT_EQ(vh::apply_table(t, config), "");
  EXPECT_DOUBLE_EQ(t.added_later, 3.0);
  EXPECT_EQ(t.inner.steps, 9);
  EXPECT_EQ(t.mode, test_only::Mode::kSlow);
}

TEST(HarnessSettings, BadInputNamesTheKeyAsTyped) {
  test_only::Toy t;
  EXPECT_EQ(vh::apply_assignments(t, "added_later=x"), "added_later: expected a number, got 'x'");
  EXPECT_EQ(vh::apply_assignments(t, "inner.steps=2.5"), "inner.steps: expected a whole number, got 2.5");
  EXPECT_EQ(vh::apply_assignments(t, "mode=medium"), "mode: expected one of 'fast' or 'slow', got 'medium'");
  EXPECT_EQ(vh::apply_assignments(t, "weights=[1, 2]"), "weights: expected a number or an array of 4 numbers, got [1, 2]");
  EXPECT_EQ(vh::apply_assignments(t, "added_later=inf"), "added_later: expected a finite number, got inf");
  const std::string unknown = vh::apply_assignments(t, "bogus=1");
  EXPECT_NE(unknown.find("unknown setting 'bogus'"), std::string::npos) << unknown;
  EXPECT_NE(unknown.find("added_later"), std::string::npos) << unknown;  // lists the new field
  EXPECT_EQ(vh::apply_assignments(t, "novalue"), "'novalue': expected NAME=VALUE");
}

TEST(HarnessSettings, FlatKeywordsReachTheirFields) {
  veloce::ExFastNmpcPdSettings s;
  EXPECT_EQ(vh::apply_assignments(s, "period=2e-4,lambda_=100,observer=false,nmpc=false"), "");
  EXPECT_DOUBLE_EQ(s.period, 2e-4);  // T_e: one setting
  EXPECT_DOUBLE_EQ(s.parameterization.lambda, 100.0);
  EXPECT_FALSE(s.observer.enabled);
  EXPECT_FALSE(s.nmpc_enabled);
}

TEST(HarnessSettings, TheReportHasEveryFieldOfTheControllerSettings) {
  // diagonal_scaling was missing from the hand-written report; the list has it.
  const std::string json = vh::fields_json(veloce::ExFastNmpcPdSettings{});
  EXPECT_NE(json.find("\"diagonal_scaling\":true"), std::string::npos) << json;
  int leaves = 0;
  const veloce::ExFastNmpcPdSettings defaults;
  veloce::for_each_leaf(defaults, [&](const veloce::LeafField& leaf, const auto&) {
    ++leaves;
    EXPECT_NE(json.find("\"" + std::string(leaf.name) + "\":"), std::string::npos) << leaf.path;
  });
  EXPECT_GT(leaves, 40);  // every leaf of the list, whatever it holds today
  const std::string plant = vh::fields_json(veloce::PlantOptions{});
  EXPECT_NE(plant.find("\"coulomb_friction\":[0.02, 0.02, 0.02, 0.02]"), std::string::npos) << plant;
  EXPECT_NE(plant.find("\"stribeck_friction\""), std::string::npos) << plant;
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
