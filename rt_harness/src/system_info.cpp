#include <veloce/harness/system_info.hpp>

#include <fcntl.h>
#include <sys/utsname.h>
#include <unistd.h>

#include <cctype>
#include <cerrno>
#include <cstring>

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

std::string preemption_model(const PreemptionSources& in, std::string* source) {
  auto from = [source](const char* where) {
    if (source != nullptr) *source = where;
  };
  if (trim(in.sys_kernel_realtime) == "1" || has_word(in.uname_version, "PREEMPT_RT")) {
    from(trim(in.sys_kernel_realtime) == "1" ? "/sys/kernel/realtime" : "uname -v");
    return "PREEMPT_RT";
  }
  // debugfs sched/preempt lists the modes with the current one in parentheses.
  std::string mode;
  const std::size_t open = in.debugfs_preempt.find('(');
  const std::size_t close = in.debugfs_preempt.find(')', open == std::string::npos ? 0 : open);
  if (open != std::string::npos && close != std::string::npos) {
    mode = in.debugfs_preempt.substr(open + 1, close - open - 1);
    from("/sys/kernel/debug/sched/preempt (current mode)");
  }
  if (mode.empty()) {
    std::istringstream words(in.kernel_cmdline);
    std::string w;
    while (words >> w) {
      if (w.rfind("preempt=", 0) == 0) mode = w.substr(8);
    }
    if (!mode.empty()) from("preempt= on /proc/cmdline (boot mode; debugfs unreadable)");
  }
  if (mode.empty() && !trim(in.boot_log_mode).empty()) {
    mode = trim(in.boot_log_mode);
    from("'Dynamic Preempt:' in the kernel log (boot mode; debugfs unreadable)");
  }
  if (has_word(in.uname_version, "PREEMPT_DYNAMIC")) {
    if (mode.empty()) {
      from("uname -v (mode unreadable: no debugfs, no preempt= and no kernel log)");
      return "PREEMPT_DYNAMIC (mode unknown)";
    }
    return "PREEMPT_DYNAMIC (" + mode + ")";
  }
  if (has_word(in.uname_version, "PREEMPT")) {
    from("uname -v");
    return "PREEMPT";
  }
  from("uname -v");
  return "none or voluntary (no PREEMPT in uname -v)";
}

namespace {

// The kernel log, one record per read(); only root may read it (dmesg_restrict).
std::string boot_log_preempt_mode() {
  const int fd = open("/dev/kmsg", O_RDONLY | O_NONBLOCK | O_CLOEXEC);
  if (fd < 0) return {};
  std::string mode;
  char record[8192];
  for (int i = 0; i < 100000; ++i) {
    const ssize_t n = read(fd, record, sizeof record - 1);
    if (n < 0 && errno == EPIPE) continue;  // a record was overwritten while reading: skip it
    if (n <= 0) break;                       // EAGAIN: the end of the log
    record[n] = '\0';
    const char* hit = std::strstr(record, "Dynamic Preempt: ");
    if (hit != nullptr) {
      std::istringstream rest(hit + 17);
      rest >> mode;
      break;
    }
  }
  close(fd);
  return mode;
}

}  // namespace

std::vector<double> read_steal_ms() {
  std::vector<double> steal;
  std::istringstream stat(read_file("/proc/stat"));
  const double ms_per_tick = 1000.0 / static_cast<double>(sysconf(_SC_CLK_TCK));
  std::string line;
  while (std::getline(stat, line)) {
    // "cpuN user nice system idle iowait irq softirq steal ...": the per-CPU lines only.
    if (line.rfind("cpu", 0) != 0 || line.size() < 4 || !std::isdigit(static_cast<unsigned char>(line[3]))) continue;
    std::istringstream fields(line);
    std::string name;
    long long v[8] = {0, 0, 0, 0, 0, 0, 0, 0};
    fields >> name;
    for (long long& x : v) fields >> x;
    steal.push_back(static_cast<double>(v[7]) * ms_per_tick);
  }
  return steal;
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
  PreemptionSources sources;
  sources.sys_kernel_realtime = read_file("/sys/kernel/realtime");
  sources.debugfs_preempt = read_file("/sys/kernel/debug/sched/preempt");
  sources.kernel_cmdline = read_file("/proc/cmdline");
  sources.uname_version = info.version;
  if (sources.debugfs_preempt.empty() && sources.kernel_cmdline.find("preempt=") == std::string::npos) {
    sources.boot_log_mode = boot_log_preempt_mode();
  }
  info.realtime_kernel = trim(sources.sys_kernel_realtime) == "1";
  info.preemption_model = preemption_model(sources, &info.preemption_source);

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
