// Validation runs once per construction (docs/architecture.md, "Settings: one field list"):
// the owner of a settings tree validates it, and the parts it builds (parameterization,
// problem, solver, observer) take it as Prevalidated. Counted by require_valid (error.hpp),
// through which every constructor's check goes.

#include <gtest/gtest.h>

#include <veloce/classical_nmpc.hpp>
#include <veloce/error.hpp>
#include <veloce/ex_fast_nmpc_pd.hpp>
#include <veloce/fast_gradient_solver.hpp>
#include <veloce/nlopt_parameterized_nmpc.hpp>
#include <veloce/pd_controller.hpp>
#include <veloce/pd_feedforward.hpp>
#include <veloce/plant.hpp>
#include <veloce/state_observer.hpp>

namespace {

template <class Make>
std::uint64_t validations_of(Make&& make) {
  const std::uint64_t before = veloce::settings_validations();
  make();
  return veloce::settings_validations() - before;
}

}  // namespace

TEST(SettingsValidation, EveryControllerConstructionValidatesOnce) {
  const veloce::Model model;
  EXPECT_EQ(validations_of([] { veloce::PdController c; }), 1u);
  EXPECT_EQ(validations_of([&] { veloce::PdFeedforwardController c(model); }), 1u);
  EXPECT_EQ(validations_of([&] { veloce::ExFastNmpcPd c(model); }), 1u);
  EXPECT_EQ(validations_of([&] { veloce::NloptParameterizedNmpc c(model); }), 1u);
  EXPECT_EQ(validations_of([&] { veloce::ClassicalNmpc c(model); }), 1u);
  // The plant: its options and its robot's parameters, once each.
  EXPECT_EQ(validations_of([] { veloce::Plant p(veloce::Params{}, veloce::PlantOptions{}); }), 2u);
  EXPECT_EQ(validations_of([] { veloce::Plant p(veloce::Params{}, veloce::PlantOptions::realistic()); }), 2u);
  EXPECT_EQ(validations_of([] { veloce::Model m; }), 1u);  // Params::validate is counted too
}

TEST(SettingsValidation, APartBuiltOnItsOwnStillValidates) {
  EXPECT_EQ(validations_of([] { veloce::FastGradientSolver s; }), 1u);
  EXPECT_EQ(validations_of([] { veloce::StateObserver o; }), 1u);
  veloce::FastGradientSettings bad;
  bad.max_iterations = 0;
  EXPECT_THROW(veloce::FastGradientSolver{bad}, veloce::InvalidArgument);
}

TEST(SettingsValidation, TheOneValidationStillRejectsABadPart) {
  veloce::ExFastNmpcPdSettings s;
  s.solver.beta = 2.0;  // checked by the owner's validation, not by the solver's constructor
  try {
    veloce::ExFastNmpcPd c(veloce::Model{}, s);
    FAIL() << "no error";
  } catch (const veloce::InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find("solver.beta"), std::string::npos) << e.what();
  }
  s = {};
  s.observer.bandwidth_hz = -1.0;
  EXPECT_THROW(veloce::ExFastNmpcPd(veloce::Model{}, s), veloce::InvalidArgument);
}
