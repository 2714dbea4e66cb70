// Sensitivity of the Ex-Fast NMPC-PD to its design choices (docs/controllers.md): the paper
// scenario on the default plant, one setting changed at a time, RMSE and improvement over
// the PD. Deterministic; takes about a minute.
//
//   build/dev/cpp/bench/controller_sensitivity
#include <veloce/veloce.hpp>
#include <cstdio>
#include <functional>
using namespace veloce;
int main(){ Model model; auto traj=paper_scenario(model); Plant p0; PdController pd; auto a=tracking_metrics(simulate(pd,traj,p0));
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
}
