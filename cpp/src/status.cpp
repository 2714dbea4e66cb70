#include <atomic>
#include <veloce/error.hpp>
#include <veloce/status.hpp>

namespace veloce {

const char* to_string(ModelStatus status) noexcept {
  switch (status) {
    case ModelStatus::kOk:
      return "ok";
    case ModelStatus::kNotFinite:
      return "input is not finite (NaN or infinity)";
    case ModelStatus::kOutOfReach:
      return "pose is out of reach of the kinematic chains";
    case ModelStatus::kSerialSingularity:
      return "serial singularity (an arm is aligned with its forearm)";
    case ModelStatus::kParallelSingularity:
      return "parallel singularity (the forearms lose rank)";
    case ModelStatus::kNotConverged:
      return "forward kinematics did not converge";
  }
  return "unknown status";
}

namespace {
std::atomic<std::uint64_t> validations{0};
}  // namespace

void require_valid(const std::string& error, const char* what) {
  validations.fetch_add(1, std::memory_order_relaxed);
  if (!error.empty()) throw InvalidArgument(std::string(what) + ": " + error);
}

std::uint64_t settings_validations() noexcept { return validations.load(std::memory_order_relaxed); }

std::string first_part_error(std::initializer_list<SettingsPart> parts) {
  for (const SettingsPart& part : parts) {
    if (!part.error.empty()) return std::string(part.name) + "." + part.error;
  }
  return {};
}

void throw_if_error(ModelStatus status, const std::string& what) {
  if (status != ModelStatus::kOk) throw InvalidArgument(what + ": " + to_string(status));
}

}  // namespace veloce
