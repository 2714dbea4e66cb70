#pragma once
//! The one exception of the harness, thrown only outside the loop: bad arguments, a refused
//! real-time setup under --require-rt, an output file that cannot be written. Each carries the
//! process exit code main() returns for it.

#include <stdexcept>
#include <string>

namespace veloce::harness {

//! Exit codes of veloce-rt-harness (docs/harness.md).
enum class ExitCode : int {
  kOk = 0,                //!< the run completed
  kRuntimeError = 1,      //!< setup or I/O failed (e.g. the JSON file cannot be written)
  kBadArguments = 2,      //!< a bad command line; nothing ran
  kRealtimeRefused = 3,   //!< --require-rt and SCHED_FIFO or mlockall was refused; nothing ran
  kHalted = 4,            //!< the loop ran but was halted (--halt-after-misses, --on-fault halt)
  //! The loop ran until the drives tripped on the following error (HaltReason::kFollowingErrorTrip):
  //! a halt of its own code, since it says the robot left its reference, not that the harness
  //! chose to stop.
  kTripped = 5,
};

//! A failure with the exit code it maps to; the message is meant for a human.
class HarnessError : public std::runtime_error {
 public:
  HarnessError(ExitCode code, const std::string& message) : std::runtime_error(message), code_(code) {}
  ExitCode code() const noexcept { return code_; }

 private:
  ExitCode code_;
};

}  // namespace veloce::harness
