// The result records' field lists (docs/architecture.md, "Where to add a result field") name
// every member once: the visited members lie inside the struct, do not overlap, and fill it
// up to its padding, so a member (of the struct's alignment or larger) added to a record but not
// to its list fails here. Their dicts
// and reports are generated from the lists (python/tests/test_result_fields.py,
// rt_harness/tests/test_harness_time_scaling.cpp).

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include <gtest/gtest.h>

#include <veloce/box_solver.hpp>
#include <veloce/controller.hpp>
#include <veloce/field_list.hpp>
#include <veloce/nlopt_solver.hpp>
#include <veloce/run_metrics.hpp>
#include <veloce/simulation.hpp>
#include <veloce/time_scaling.hpp>

namespace {

template <class R>
void expect_list_covers(const char* record) {
  const R r{};
  const auto base = reinterpret_cast<std::uintptr_t>(&r);
  std::vector<std::pair<std::size_t, std::size_t>> spans;  // offset, size
  std::set<std::string> names;
  visit_fields(r, [&](const char* name, const auto& member, const veloce::FieldDoc& doc) {
    EXPECT_TRUE(names.insert(name).second) << record << ": " << name << " twice";
    EXPECT_NE(doc.doc[0], '\0') << record << ": " << name << " has no doc";
    spans.emplace_back(reinterpret_cast<std::uintptr_t>(&member) - base, sizeof(member));
  });
  std::sort(spans.begin(), spans.end());
  // Between the members and after them only padding: less than the struct's alignment each.
  std::size_t end = 0;
  for (const auto& [offset, size] : spans) {
    EXPECT_GE(offset, end) << record << ": members overlap";
    EXPECT_LT(offset - end, alignof(R)) << record << ": a member before offset " << offset << " is not in the list";
    end = offset + size;
  }
  EXPECT_LE(end, sizeof(R)) << record;
  EXPECT_LT(sizeof(R) - end, alignof(R)) << record << ": a member at the end is not in the list";
}

}  // namespace

TEST(ResultFields, EveryMemberOfEveryRecordIsInItsList) {
  expect_list_covers<veloce::StepInfo>("StepInfo");
  expect_list_covers<veloce::SolveInfo>("SolveInfo");
  expect_list_covers<veloce::NloptResult>("NloptResult");
  expect_list_covers<veloce::RunMetrics>("RunMetrics");
  expect_list_covers<veloce::TimeScalingStep>("TimeScalingStep");
  expect_list_covers<veloce::TimeScalingMetrics>("TimeScalingMetrics");
  expect_list_covers<veloce::TrackingMetrics>("TrackingMetrics");
}

TEST(ResultFields, EveryStatusHasOneSpelling) {
  for (const auto& n : enum_names(veloce::ControllerStatus{})) EXPECT_STREQ(to_string(n.value), n.name);
  for (const auto& n : enum_names(veloce::SolverStatus{})) EXPECT_STREQ(to_string(n.value), n.name);
  for (const auto& n : enum_names(veloce::TimeScalingStatus{})) EXPECT_STREQ(to_string(n.value), n.name);
  EXPECT_EQ(veloce::kControllerStatusCount, 5);
  EXPECT_STREQ(to_string(veloce::ControllerStatus::kSolverFailure), "solver_failure");
  EXPECT_STREQ(to_string(veloce::SolverStatus::kNotFinite), "not_finite");
}
