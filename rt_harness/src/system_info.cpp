#include <veloce/harness/system_info.hpp>

#include <sys/utsname.h>
#include <unistd.h>

#include <cstdlib>
#include <fstream>
#include <sstream>

namespace veloce::harness {

namespace {

std::string read_file(const char* path) {
  std::ifstream in(path);
  if (!in) return {};
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

std::string trim(const std::string& s) {
  const std::size_t b = s.find_first_not_of(" \t\r\n");
  if (b == std::string::npos) return {};
  const std::size_t e = s.find_last_not_of(" \t\r\n");
  return s.substr(b, e - b + 1);
}

bool has_word(const std::string& text, const std::string& word) {
  std::istringstream in(text);
  std::string w;
  while (in >> w) {
    if (w == word) return true;
  }
  return false;
}

}  // namespace

std::string preemption_model(const std::string& sys_kernel_realtime, const std::string& debugfs_preempt,
                             const std::string& uname_version) {
  if (trim(sys_kernel_realtime) == "1" || has_word(uname_version, "PREEMPT_RT")) return "PREEMPT_RT";
  std::string current;
  // debugfs sched/preempt lists the modes with the current one in parentheses.
  const std::size_t open = debugfs_preempt.find('(');
  const std::size_t close = debugfs_preempt.find(')', open == std::string::npos ? 0 : open);
  if (open != std::string::npos && close != std::string::npos) current = debugfs_preempt.substr(open + 1, close - open - 1);
  if (has_word(uname_version, "PREEMPT_DYNAMIC")) {
    return current.empty() ? "PREEMPT_DYNAMIC (current mode unknown: debugfs sched/preempt unreadable)"
                           : "PREEMPT_DYNAMIC (" + current + ")";
  }
  if (has_word(uname_version, "PREEMPT")) return "PREEMPT";
  if (!current.empty()) return current;
  return "none or voluntary (no PREEMPT in uname -v)";
}

SystemInfo read_system_info() {
  SystemInfo info;
  utsname u{};
  if (uname(&u) == 0) {
    info.sysname = u.sysname;
    info.nodename = u.nodename;
    info.release = u.release;
    info.version = u.version;
    info.machine = u.machine;
  }
  const std::string realtime = read_file("/sys/kernel/realtime");
  info.realtime_kernel = trim(realtime) == "1";
  info.preemption_model = preemption_model(realtime, read_file("/sys/kernel/debug/sched/preempt"), info.version);

  std::istringstream cpuinfo(read_file("/proc/cpuinfo"));
  std::string line;
  while (std::getline(cpuinfo, line)) {
    const std::size_t colon = line.find(':');
    if (colon == std::string::npos) continue;
    const std::string key = trim(line.substr(0, colon));
    if (key == "model name" && info.cpu_model.empty()) info.cpu_model = trim(line.substr(colon + 1));
    if (key == "flags" && has_word(line.substr(colon + 1), "hypervisor")) info.hypervisor = true;
  }
  info.online_cpus = static_cast<int>(sysconf(_SC_NPROCESSORS_ONLN));
  info.clocksource = trim(read_file("/sys/devices/system/clocksource/clocksource0/current_clocksource"));
  const std::string runtime = trim(read_file("/proc/sys/kernel/sched_rt_runtime_us"));
  const std::string period = trim(read_file("/proc/sys/kernel/sched_rt_period_us"));
  info.rt_runtime_us = std::strtol(runtime.c_str(), nullptr, 10);  // 0 when missing
  info.rt_period_us = std::strtol(period.c_str(), nullptr, 10);
  return info;
}

}  // namespace veloce::harness
