#pragma once
//! Umbrella header of veloce-rt.

#include <veloce/box_solver.hpp>
#include <veloce/closed_loop.hpp>
#include <veloce/controller.hpp>
#include <veloce/error.hpp>
#include <veloce/ex_fast_nmpc_pd.hpp>
#include <veloce/fast_gradient_solver.hpp>
#include <veloce/loop_states.hpp>
#include <veloce/model.hpp>
#include <veloce/nmpc_problem.hpp>
#include <veloce/parameterization.hpp>
#include <veloce/parameterized_nmpc_pd.hpp>
#include <veloce/pd_controller.hpp>
#include <veloce/pd_feedforward.hpp>
#include <veloce/params.hpp>
#include <veloce/plant.hpp>
#include <veloce/reference.hpp>
#include <veloce/run_metrics.hpp>
#include <veloce/sampled_trajectory.hpp>
#include <veloce/simulation.hpp>
#include <veloce/state_observer.hpp>
#include <veloce/status.hpp>
#include <veloce/structural_compliance.hpp>
#include <veloce/time_scaling.hpp>
#include <veloce/trajectory.hpp>
#include <veloce/types.hpp>
