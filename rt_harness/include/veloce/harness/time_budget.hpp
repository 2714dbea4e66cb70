#pragma once
//! The solver time budget of a harness run (docs/harness.md, "The solver's time budget"): a
//! controller with the setting time_budget_us (exfast and the kinds built on it) runs in the
//! loop with a budget of kDefaultTimeBudgetFraction of the period unless the user sets one.
//!
//! "Default" and "explicit" are told apart by where the value comes from, not by its value:
//! the default is one more layer of the settings, applied right after the period and before
//! anything the user typed (the --config file's time_budget_us, --time-budget-us, the
//! --controller spec's time_budget_us=), so any explicit value replaces it, 0 (no budget)
//! included. Outside the harness (the library, Python) the setting's own default, 0, stays:
//! a simulation has no deadline.

#include <string>

namespace veloce::harness {

//! The default budget's share of the control period [-]. The period must also hold the
//! controller's work outside the solver (observer, reference, PD), the plant the harness steps
//! in the same cycle and the wake-up latency (tens of µs on a VM, docs/harness.md), so the
//! solver gets less than half of it. The budget is checked between the solver's evaluations,
//! and an evaluation as long as the last one must still fit (docs/controllers.md, "Time
//! budget"), so the solver's time stays within it.
constexpr double kDefaultTimeBudgetFraction = 0.4;

//! The default budget of a loop of period period_us [µs]: 40 µs at the 10 kHz default.
constexpr double default_time_budget_us(int period_us) noexcept {
  return kDefaultTimeBudgetFraction * static_cast<double>(period_us);
}

//! The budget a run's controller was built with, and what set it (the report states both).
struct TimeBudget {
  bool applies = false;  //!< the controller has the setting time_budget_us (false: pd, nlopt, none, ...)
  double us = 0.0;       //!< the budget [µs]; 0: none
  //! "default" (40 % of the period), "--config FILE", "--time-budget-us" or "--controller";
  //! empty when the setting does not apply
  std::string source;
};

}  // namespace veloce::harness
