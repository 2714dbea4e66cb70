#pragma once
//! What the report says about the machine: kernel, preemption model, CPU, clock source.

#include <string>
#include <vector>

namespace veloce::harness {

//! The machine a run happened on.
struct SystemInfo {
  std::string sysname, nodename, release, version, machine;  //!< uname(2)
  std::string preemption_model;   //!< "PREEMPT_RT", "PREEMPT_DYNAMIC (full)", "PREEMPT", ...
  std::string preemption_source;  //!< where the mode in parentheses came from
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

//! Where a PREEMPT_DYNAMIC kernel's mode can be read, best first.
struct PreemptionSources {
  std::string sys_kernel_realtime;  //!< /sys/kernel/realtime ("1" on PREEMPT_RT)
  std::string debugfs_preempt;      //!< /sys/kernel/debug/sched/preempt: "none voluntary (full)", the current mode
  std::string kernel_cmdline;       //!< /proc/cmdline: preempt=<mode> chooses the boot mode
  std::string boot_log_mode;        //!< "Dynamic Preempt: <mode>" of the kernel log (/dev/kmsg, root only)
  std::string uname_version;        //!< uname -v: "... PREEMPT_DYNAMIC ..." or "PREEMPT_RT" or "PREEMPT"
};

//! The preemption model, and in `source` where its mode came from.
std::string preemption_model(const PreemptionSources& sources, std::string* source = nullptr);

//! Steal time per CPU from /proc/stat [ms]: time the hypervisor ran something else while
//! this virtual CPU wanted to run. Empty when unreadable.
std::vector<double> read_steal_ms();

}  // namespace veloce::harness
