#pragma once
//! The allocations of a controller's steps in a closed loop on a plant: the one loop of the
//! "steps with X do not allocate" tests (only step() is counted, not the plant).

#include <veloce/controller.hpp>
#include <veloce/plant.hpp>
#include <veloce/reference.hpp>

#include "alloc_counter.hpp"

namespace veloce::testing {

//! What `steps` periods of the loop gave: the allocations inside controller.step(), and whether
//! every torque was finite and every plant step succeeded (the loop stops at the first that
//! was not).
struct StepAllocations {
  long allocations = 0;
  bool torques_finite = true;
  bool plant_ok = true;
};

//! Runs controller and plant (already reset) for `steps` periods of the plant's period on
//! `reference`, counting the allocations of each controller.step().
inline StepAllocations count_step_allocations(Controller& controller, const Reference& reference, Plant& plant,
                                              int steps) {
  StepAllocations out;
  for (int k = 0; k < steps; ++k) {
    const Measurement m{plant.measured_position(), plant.measured_velocity()};
    Vec4 torque;
    {
      AllocationCounter counter;
      controller.step(m, reference, k * plant.options().period, torque);
      out.allocations += counter.count();
    }
    out.torques_finite = torque.allFinite();
    out.plant_ok = out.torques_finite && plant.step(torque).status == ModelStatus::kOk;
    if (!out.plant_ok) break;
  }
  return out;
}

}  // namespace veloce::testing
