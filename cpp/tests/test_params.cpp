#include <gtest/gtest.h>

#include <veloce/error.hpp>
#include <veloce/model.hpp>
#include <veloce/params.hpp>

namespace veloce {
namespace {

TEST(Params, DefaultsAreValid) {
  Params p;
  EXPECT_EQ(p.validation_error(), "");
  EXPECT_NO_THROW(p.validate());
}

TEST(Params, DerivedConstantsMatchTheModelTable) {
  const Model model;
  const ModelConstants& c = model.constants();
  EXPECT_NEAR(c.I_tot, 0.0499, 1e-12);  // 0.041 + 0.0053 + 0.3^2 * 0.04
  EXPECT_NEAR(c.m_sum, 0.417, 1e-12);
  EXPECT_NEAR(c.m_up, 0.2085, 1e-12);
  EXPECT_NEAR(c.k, 0.1 / (2 * M_PI), 1e-15);
  // arm mass 3 I_arm / L_a^2 = 0.17667 kg at r_G = 0.15 m, elbow mass 0.04 kg at 0.3 m
  EXPECT_NEAR(c.gq, (0.3 * 0.04 + 3 * 0.0053 / 0.09 * 0.15) * 9.81, 1e-12);
  EXPECT_NEAR(model.home_pose()[2], -0.62450, 5e-6);
}

struct BadField {
  const char* name;
  void (*spoil)(Params&);
};

class ParamsRejects : public ::testing::TestWithParam<BadField> {};

TEST_P(ParamsRejects, NamesTheField) {
  Params p;
  GetParam().spoil(p);
  const std::string error = p.validation_error();
  EXPECT_NE(error.find(GetParam().name), std::string::npos) << error;
  try {
    Model model(p);
    FAIL() << "Model accepted invalid params";
  } catch (const InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find(GetParam().name), std::string::npos) << e.what();
  }
}

INSTANTIATE_TEST_SUITE_P(
    Fields, ParamsRejects,
    ::testing::Values(BadField{"base_radius", [](Params& p) { p.base_radius = -0.3; }},
                      BadField{"arm_length", [](Params& p) { p.arm_length = 0.0; }},
                      BadField{"forearm_length", [](Params& p) { p.forearm_length = std::nan(""); }},
                      BadField{"plate_mass", [](Params& p) { p.plate_mass = -1.0; }},
                      BadField{"forearm_mass", [](Params& p) { p.forearm_mass = -0.1; }},
                      BadField{"actuator_inertia", [](Params& p) { p.actuator_inertia = 0.0; }},
                      BadField{"screw_lead", [](Params& p) { p.screw_lead = 0.0; }},
                      BadField{"payload_mass", [](Params& p) { p.payload_mass = -2.0; }},
                      BadField{"upper_mass_share", [](Params& p) { p.upper_mass_share = 1.5; }},
                      BadField{"drives_upper", [](Params& p) { p.drives_upper = {false, false, false, false}; }},
                      BadField{"impossible geometry", [](Params& p) { p.forearm_length = 0.4; }}),
    [](const ::testing::TestParamInfo<BadField>& param_info) {
      std::string n = param_info.param.name;
      for (char& ch : n) {
        if (ch == ' ') ch = '_';
      }
      return n;
    });

// Finite is not enough: a value the dynamics overflow on is refused where it is set, by name
// (a 1e308 kg plate used to pass and fail later as a "parallel singularity").
INSTANTIATE_TEST_SUITE_P(
    Bounds, ParamsRejects,
    ::testing::Values(BadField{"plate_mass", [](Params& p) { p.plate_mass = 1e308; }},
                      BadField{"payload_mass", [](Params& p) { p.payload_mass = 1e30; }},
                      BadField{"actuator_inertia", [](Params& p) { p.actuator_inertia = 1e150; }},
                      BadField{"arm_length", [](Params& p) { p.arm_length = 1e-300; }},
                      BadField{"screw_lead", [](Params& p) { p.screw_lead = 1e-300; }},
                      BadField{"gravity", [](Params& p) { p.gravity = 1e308; }},
                      BadField{"upper_offset", [](Params& p) { p.upper_offset = -1e308; }}),
    [](const ::testing::TestParamInfo<BadField>& param_info) { return std::string(param_info.param.name); });

}  // namespace
}  // namespace veloce
