#include <veloce/harness/realtime.hpp>

#include <alloca.h>
#include <malloc.h>
#include <pthread.h>
#include <sched.h>
#include <fcntl.h>
#include <sys/mman.h>
#include <sys/prctl.h>
#include <unistd.h>

#include <cerrno>
#include <cstdint>
#include <cstring>

#include <veloce/harness/errors.hpp>

namespace veloce::harness {

namespace {

int os_lock_memory() { return mlockall(MCL_CURRENT | MCL_FUTURE) == 0 ? 0 : errno; }
int os_unlock_memory() { return munlockall() == 0 ? 0 : errno; }
int os_set_fifo(int priority) {
  sched_param p{};
  p.sched_priority = priority;
  return pthread_setschedparam(pthread_self(), SCHED_FIFO, &p);
}
int os_set_other() {
  sched_param p{};
  p.sched_priority = 0;
  return pthread_setschedparam(pthread_self(), SCHED_OTHER, &p);
}
int os_set_affinity(int cpu) {
  if (cpu < 0 || cpu >= CPU_SETSIZE) return EINVAL;
  cpu_set_t set;
  CPU_ZERO(&set);
  CPU_SET(cpu, &set);
  return pthread_setaffinity_np(pthread_self(), sizeof(set), &set);
}

std::string error_text(int error) { return std::string(std::strerror(error)) + " (errno " + std::to_string(error) + ")"; }

void read_back(RealtimeState& state) {
  int policy = SCHED_OTHER;
  sched_param p{};
  if (pthread_getschedparam(pthread_self(), &policy, &p) == 0) {
    state.policy = policy == SCHED_FIFO ? "SCHED_FIFO" : policy == SCHED_RR ? "SCHED_RR" : "SCHED_OTHER";
    state.priority = p.sched_priority;
  }
  state.affinity.clear();
  cpu_set_t set;
  CPU_ZERO(&set);
  if (pthread_getaffinity_np(pthread_self(), sizeof(set), &set) == 0) {
    for (int cpu = 0; cpu < CPU_SETSIZE; ++cpu) {
      if (CPU_ISSET(cpu, &set)) state.affinity.push_back(cpu);
    }
  }
}

}  // namespace

SystemCalls SystemCalls::os() noexcept {
  SystemCalls calls;
  calls.lock_memory = &os_lock_memory;
  calls.unlock_memory = &os_unlock_memory;
  calls.set_fifo = &os_set_fifo;
  calls.set_other = &os_set_other;
  calls.set_affinity = &os_set_affinity;
  return calls;
}

RealtimeState prepare_realtime(const RealtimeRequest& request, const SystemCalls& calls) {
  RealtimeState state;
  state.priority_requested = request.priority;
  state.mlockall_requested = request.lock_memory;
  state.cpu_requested = request.cpu;

  if (request.cpu >= 0) {
    const int error = calls.set_affinity(request.cpu);
    if (error != 0) {
      throw HarnessError(ExitCode::kBadArguments,
                         "--cpu " + std::to_string(request.cpu) + ": cannot run there: " + error_text(error) +
                             "; online CPUs: 0.." + std::to_string(sysconf(_SC_NPROCESSORS_ONLN) - 1));
    }
  }
  if (request.lock_memory) {
    // Keep freed memory in the process: a trim after the loop's buffers were faulted in
    // would hand pages back and fault them in again on the next allocation.
    mallopt(M_TRIM_THRESHOLD, -1);
    mallopt(M_MMAP_MAX, 0);
    const int error = calls.lock_memory();
    state.mlockall_ok = error == 0;
    if (error != 0) {
      state.mlockall_error = error_text(error);
      state.warnings.push_back("mlockall(MCL_CURRENT | MCL_FUTURE) refused: " + state.mlockall_error +
                               "; memory is not locked and the loop may take page faults (needs CAP_IPC_LOCK "
                               "or a larger RLIMIT_MEMLOCK)");
    }
  }
  if (request.cpu_dma_latency_us >= 0) {
    // The request holds while the file stays open (Documentation/power/pm_qos_interface.rst).
    const int fd = open("/dev/cpu_dma_latency", O_RDWR | O_CLOEXEC);
    const std::int32_t value = request.cpu_dma_latency_us;
    if (fd >= 0 && write(fd, &value, sizeof value) == static_cast<ssize_t>(sizeof value)) {
      state.cpu_dma_latency_fd = fd;
      state.cpu_dma_latency_us = value;
    } else {
      state.cpu_dma_latency_error = "/dev/cpu_dma_latency: " + error_text(errno);
      if (fd >= 0) close(fd);
    }
  }
  read_back(state);
  return state;
}

void enter_realtime(const RealtimeRequest& request, RealtimeState& state, const SystemCalls& calls) {
  if (request.priority > 0) {
    const int error = calls.set_fifo(request.priority);
    state.fifo = error == 0;
    if (error != 0) {
      state.fifo_error = error_text(error);
      state.warnings.push_back("SCHED_FIFO priority " + std::to_string(request.priority) + " refused: " +
                               state.fifo_error + "; running under SCHED_OTHER (needs CAP_SYS_NICE or "
                               "RLIMIT_RTPRIO >= the priority)");
    }
  }
  read_back(state);  // the report states what the kernel says, not what was asked
  prctl(PR_SET_TIMERSLACK, 1UL, 0UL, 0UL, 0UL);
  state.timer_slack_ns = prctl(PR_GET_TIMERSLACK, 0UL, 0UL, 0UL, 0UL);
  prefault_stack(request.stack_prefault_bytes);
}

void leave_realtime(RealtimeState& state, const SystemCalls& calls) noexcept {
  if (state.fifo) calls.set_other();
  if (state.mlockall_ok) calls.unlock_memory();
  if (state.cpu_dma_latency_fd >= 0) close(state.cpu_dma_latency_fd);
  state.cpu_dma_latency_fd = -1;
}

// noinline: the array must live in a frame below the caller's, where the loop's frames will be.
__attribute__((noinline)) void prefault_stack(std::size_t bytes) noexcept {
  constexpr std::size_t kMax = 1024 * 1024;
  if (bytes > kMax) bytes = kMax;
  volatile unsigned char* buffer = static_cast<volatile unsigned char*>(alloca(bytes == 0 ? 1 : bytes));
  const std::size_t page = static_cast<std::size_t>(sysconf(_SC_PAGESIZE));
  for (std::size_t i = 0; i < bytes; i += page) buffer[i] = 0;
}

void prefault(void* data, std::size_t bytes) noexcept {
  volatile unsigned char* p = static_cast<volatile unsigned char*>(data);
  const std::size_t page = static_cast<std::size_t>(sysconf(_SC_PAGESIZE));
  for (std::size_t i = 0; i < bytes; i += page) p[i] = p[i];
  if (bytes > 0) p[bytes - 1] = p[bytes - 1];
}

}  // namespace veloce::harness
