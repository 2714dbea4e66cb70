#pragma once
//! What the report says about the machine: kernel, preemption model, CPU, clock source.

#include <string>

namespace veloce::harness {

//! The machine a run happened on.
struct SystemInfo {
  std::string sysname, nodename, release, version, machine;  //!< uname(2)
  std::string preemption_model;   //!< "PREEMPT_RT", "PREEMPT_DYNAMIC (full)", "PREEMPT", ...
  bool realtime_kernel = false;   //!< /sys/kernel/realtime reads 1 (PREEMPT_RT)
  std::string cpu_model;          //!< "model name" of /proc/cpuinfo
  int online_cpus = 0;            //!< sysconf(_SC_NPROCESSORS_ONLN)
  bool hypervisor = false;        //!< the CPU flags contain "hypervisor" (a virtual machine)
  std::string clocksource;        //!< current clock source, e.g. "tsc", "kvm-clock"
  long rt_runtime_us = 0;         //!< /proc/sys/kernel/sched_rt_runtime_us (RT throttling); -1: off
  long rt_period_us = 0;          //!< /proc/sys/kernel/sched_rt_period_us
};

//! Reads it (files that are missing leave their field empty or zero).
SystemInfo read_system_info();

//! The preemption model from its sources: /sys/kernel/realtime, the debugfs
//! sched/preempt line ("none voluntary (full)" marks the current one), and uname -v.
std::string preemption_model(const std::string& sys_kernel_realtime, const std::string& debugfs_preempt,
                             const std::string& uname_version);

}  // namespace veloce::harness
