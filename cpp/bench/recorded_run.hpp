#pragma once
// The measurements bench_controllers and profile_step replay: a closed-loop run of the default
// Ex-Fast NMPC-PD on the default plant over the first 2 s of the paper scenario (motions and a
// dwell), through the library's one closed loop (veloce/closed_loop.hpp), so warm starts,
// observer and solver see in the replay what they see in operation.
#include <vector>

#include <veloce/closed_loop.hpp>
#include <veloce/veloce.hpp>

namespace veloce::bench {

//! One step's input as the controller was given it.
struct Recorded {
  Measurement measurement;
  double t;
};

//! Records what the controller is given in each period of the loop.
struct Recorder : ClosedLoopHooks {
  double period;
  std::vector<Recorded>& out;
  Recorder(double T, std::vector<Recorded>& recorded) : period(T), out(recorded) {}
  double release(long k) const noexcept { return static_cast<double>(k) * period; }
  void measured(ClosedLoopPeriod& p) { out.push_back({p.seen, p.t}); }  // outside any timed region
};

//! `steps` periods (20000: 2 s) of the default Ex-Fast NMPC-PD on the default plant.
inline std::vector<Recorded> record_paper_scenario(const PointToPointTrajectory& traj, int steps = 20000) {
  const Model model;
  Plant plant;
  plant.reset(traj.sample(0.0).X);
  ExFastNmpcPd controller(model);
  std::vector<Recorded> out;
  out.reserve(static_cast<std::size_t>(steps));
  Recorder recorder(plant.options().period, out);
  run_closed_loop(controller, &plant, traj, steps, recorder);
  return out;
}

}  // namespace veloce::bench
