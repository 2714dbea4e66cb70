#pragma once
//! Entering and leaving real-time mode for the calling thread: memory locked (mlockall), stack
//! prefaulted, CPU affinity, SCHED_FIFO. A refusal is a warning and the run goes on under
//! SCHED_OTHER; the caller decides whether that is an error (--require-rt).

#include <cstddef>
#include <string>
#include <vector>

namespace veloce::harness {

//! The system calls used, replaceable so tests can play a machine that refuses them. Each
//! returns 0 or an errno value.
struct SystemCalls {
  int (*lock_memory)() = nullptr;            //!< mlockall(MCL_CURRENT | MCL_FUTURE)
  int (*unlock_memory)() = nullptr;          //!< munlockall()
  int (*set_fifo)(int priority) = nullptr;   //!< pthread_setschedparam(self, SCHED_FIFO, priority)
  int (*set_other)() = nullptr;              //!< pthread_setschedparam(self, SCHED_OTHER, 0)
  int (*set_affinity)(int cpu) = nullptr;    //!< pthread_setaffinity_np(self, {cpu})

  //! The real ones.
  static SystemCalls os() noexcept;
};

//! What to ask for.
struct RealtimeRequest {
  int priority = 80;        //!< SCHED_FIFO priority 1..99; 0: stay under SCHED_OTHER
  int cpu = -1;             //!< -1: leave the affinity alone
  bool lock_memory = true;  //!< mlockall
  int cpu_dma_latency_us = 0;  //!< PM QoS request held on /dev/cpu_dma_latency (as cyclictest); -1: none
  std::size_t stack_prefault_bytes = 256 * 1024;  //!< stack touched once so it is resident
};

//! What was obtained, for the report.
struct RealtimeState {
  std::string policy = "SCHED_OTHER";  //!< "SCHED_FIFO" or "SCHED_OTHER", as read back
  int priority = 0;                    //!< as read back (sched_getparam)
  int priority_requested = 0;
  bool fifo = false;                   //!< SCHED_FIFO obtained
  std::string fifo_error;              //!< strerror of the refusal; empty when obtained or not asked
  bool mlockall_requested = true;
  bool mlockall_ok = false;
  std::string mlockall_error;          //!< strerror of the refusal
  int cpu_requested = -1;
  std::vector<int> affinity;           //!< CPUs the thread may run on, as read back
  int cpu_dma_latency_us = -1;         //!< the PM QoS limit held during the loop; -1: none
  std::string cpu_dma_latency_error;   //!< why it could not be held (not a real-time refusal)
  int cpu_dma_latency_fd = -1;         //!< open while the request holds
  long timer_slack_ns = -1;            //!< prctl(PR_GET_TIMERSLACK) in the loop
  std::vector<std::string> warnings;   //!< one line per refusal, also printed on stderr

  //! SCHED_FIFO as asked (or not asked: priority 0) and memory locked.
  bool realtime() const noexcept { return fifo && mlockall_ok; }
  //! Something asked for so far was refused.
  bool refused() const noexcept { return !fifo_error.empty() || (mlockall_requested && !mlockall_ok); }
};

//! Locks memory, sets affinity, and asks the idle governor for shallow C-states through
//! /dev/cpu_dma_latency (deep idle states add tens of µs to every wake-up). Call after every buffer is allocated: MCL_FUTURE under a
//! small RLIMIT_MEMLOCK would make later allocations fail. Throws HarnessError(kBadArguments)
//! when the CPU cannot be used (a bad --cpu); refusals of mlockall are recorded, not thrown.
RealtimeState prepare_realtime(const RealtimeRequest& request, const SystemCalls& calls = SystemCalls::os());

//! Switches the calling thread to SCHED_FIFO (if asked) right before the loop, sets its timer
//! slack to 1 ns (SCHED_OTHER sleeps are otherwise rounded up by 50 µs), prefaults the stack,
//! and records the outcome in state. A refusal is recorded, not thrown.
void enter_realtime(const RealtimeRequest& request, RealtimeState& state,
                    const SystemCalls& calls = SystemCalls::os());

//! Back to SCHED_OTHER, memory unlocked, PM QoS request dropped, before the statistics.
void leave_realtime(RealtimeState& state, const SystemCalls& calls = SystemCalls::os()) noexcept;

//! Writes to `bytes` of stack below the caller so later growth takes no page fault.
void prefault_stack(std::size_t bytes) noexcept;

//! Touches every page of [data, data + bytes) so it is resident before the loop.
void prefault(void* data, std::size_t bytes) noexcept;

}  // namespace veloce::harness
