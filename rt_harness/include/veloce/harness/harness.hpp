#pragma once
//! One harness run end to end, as main() performs it: build the plant, the reference and the
//! controller, preallocate and lock, run the loop, compute the statistics.

#include <ostream>
#include <string>
#include <vector>

#include <veloce/harness/cycle_record.hpp>
#include <veloce/harness/options.hpp>
#include <veloce/harness/realtime.hpp>
#include <veloce/harness/report.hpp>

namespace veloce::harness {

//! The report and the per-cycle records (for the dump).
struct HarnessRun {
  Report report;
  std::vector<CycleRecord> records;  //!< size = the cycles executed
};

//! Runs the harness. Warnings (a refused SCHED_FIFO or mlockall) go to `warnings`. Throws
//! HarnessError: kBadArguments for invalid options, kRealtimeRefused under --require-rt.
HarnessRun run_harness(const HarnessOptions& options, std::ostream& warnings,
                       const SystemCalls& calls = SystemCalls::os(), const std::string& command_line = {});

//! The main program: parses, runs, writes the report, returns the exit code (ExitCode).
int harness_main(int argc, const char* const* argv, std::ostream& out, std::ostream& err);

}  // namespace veloce::harness
