// One Plant::step (one 0.1 ms control period, 4 RK4 substeps) for each preset: the cost of the
// simulated robot, which bounds how fast sweeps and tuning run. Measured, never asserted.
#include <benchmark/benchmark.h>

#include <veloce/plant.hpp>

namespace veloce {
namespace {

void run(benchmark::State& state, const PlantOptions& options) {
  Plant plant(Params{}, options);
  const Vec4 X0(0.01, 0.02, -0.60, 0.1);
  plant.reset(X0);
  JointDynamics jd;
  plant.model().joint_dynamics(X0, Vec4::Zero(), jd);
  const Vec4 hold = jd.G;  // gravity holding torque: the plate stays in the workspace
  long k = 0;
  for (auto _ : state) {
    const Vec4 tau = hold + Vec4::Constant(0.01 * ((k++ & 1) ? 1.0 : -1.0));
    benchmark::DoNotOptimize(plant.step(tau));
    if ((k & 4095) == 0) plant.reset(X0);
  }
}

void BM_PlantStepIdeal(benchmark::State& state) { run(state, PlantOptions::ideal()); }
void BM_PlantStepDefault(benchmark::State& state) { run(state, PlantOptions{}); }
void BM_PlantStepRealistic(benchmark::State& state) { run(state, PlantOptions::realistic(0)); }
void BM_PlantStepRealisticRigid(benchmark::State& state) {
  PlantOptions o = PlantOptions::realistic(0);
  o.structural_mode_hz = 0.0;
  run(state, o);
}

BENCHMARK(BM_PlantStepIdeal);
BENCHMARK(BM_PlantStepDefault);
BENCHMARK(BM_PlantStepRealistic);
BENCHMARK(BM_PlantStepRealisticRigid);

}  // namespace
}  // namespace veloce

BENCHMARK_MAIN();
