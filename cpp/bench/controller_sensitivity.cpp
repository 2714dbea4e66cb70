// Sensitivity of the Ex-Fast NMPC-PD to its design choices (docs/controllers.md): the paper
// scenario on the default plant, one setting changed at a time, RMSE and improvement over
// the PD. Deterministic; takes about a minute.
//
//   build/dev/cpp/bench/controller_sensitivity
//   build/dev/cpp/bench/controller_sensitivity plants   (the Results table: PD and Ex-Fast per plant)
#include <veloce/veloce.hpp>
#include <cstdio>
#include <cstring>
#include <functional>
using namespace veloce;
namespace {
int plants(){ Model model; auto traj=paper_scenario(model);
 auto row=[&](const char* label, PlantOptions o){ Plant p1(Params{},o), p2(Params{},o); PdController pd; ExFastNmpcPd ex(model);
  auto a=tracking_metrics(simulate(pd,traj,p1)); auto b=tracking_metrics(simulate(ex,traj,p2));
  printf("%-26s PD %.4f %.4f %.4f | Ex-Fast %.4g %.4g %.4g | %.1f %.1f %.1f %%\n", label, a.rmse_tra_mm,a.rmse_rot_deg,a.rmse_q_deg, b.rmse_tra_mm,b.rmse_rot_deg,b.rmse_q_deg,
   100*(1-b.rmse_tra_mm/a.rmse_tra_mm),100*(1-b.rmse_rot_deg/a.rmse_rot_deg),100*(1-b.rmse_q_deg/a.rmse_q_deg));};
 row("default",PlantOptions{});
 PlantOptions payload; payload.payload_mass=0.1; row("0.1 kg unknown payload",payload);
 row("ideal sensors and plant",PlantOptions::ideal());
 PlantOptions ideal_payload=PlantOptions::ideal(); ideal_payload.payload_mass=0.1; row("ideal + 0.1 kg payload",ideal_payload);
 PlantOptions delay; delay.one_period_delay=true; row("default + one-period delay",delay);
 return 0; }
}  // namespace
int main(int argc, char** argv){ if (argc > 1 && std::strcmp(argv[1], "plants") == 0) return plants();
 Model model; auto traj=paper_scenario(model); Plant p0; PdController pd; auto a=tracking_metrics(simulate(pd,traj,p0));
 auto run=[&](const char* label, std::function<void(ExFastNmpcPdSettings&)> f){ ExFastNmpcPdSettings s; f(s); ExFastNmpcPd c(model,s); Plant p; auto b=tracking_metrics(simulate(c,traj,p));
  printf("%-28s %.4f %.4f %.4f | %.1f %.1f %.1f %%\n", label, b.rmse_tra_mm,b.rmse_rot_deg,b.rmse_q_deg,100*(1-b.rmse_tra_mm/a.rmse_tra_mm),100*(1-b.rmse_rot_deg/a.rmse_rot_deg),100*(1-b.rmse_q_deg/a.rmse_q_deg));};
 printf("PD %.4f %.4f %.4f\n", a.rmse_tra_mm,a.rmse_rot_deg,a.rmse_q_deg);
 run("default",[](auto&){});
 run("delta_max 0.02",[](auto&s){s.parameterization.delta_max=Vec4::Constant(0.02);});
 run("delta_max 0.1",[](auto&s){s.parameterization.delta_max=Vec4::Constant(0.1);});
 run("pd_in_prediction false",[](auto&s){s.cost.pd_in_prediction=false;});
 run("observer 20 Hz",[](auto&s){s.observer.bandwidth_hz=20;});
 run("observer 80 Hz",[](auto&s){s.observer.bandwidth_hz=80;});
 run("no disturbance estimate",[](auto&s){s.observer.estimate_disturbance=false;});
 run("observer off",[](auto&s){s.observer.enabled=false;});
 run("pd on drive velocity",[](auto&s){s.pd_uses_observer=false;});
 run("nmpc off (PD on observer)",[](auto&s){s.nmpc_enabled=false;});
 run("q = 2",[](auto&s){s.parameterization.q=2;});
 run("N_p 5",[](auto&s){s.cost.horizon=5;});
 run("max_iterations 10",[](auto&s){s.solver.max_iterations=10;});
 run("active_set_solves 0 (fast gradient alone)",[](auto&s){s.solver.active_set_solves=0;});
}
