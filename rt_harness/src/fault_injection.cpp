#include <veloce/harness/fault_injection.hpp>

namespace veloce::harness {

int joint_from_seed(std::uint64_t seed) noexcept {
  // splitmix64 (Steele, Lea, Flood 2014): a fixed, portable mix, unlike std::hash.
  std::uint64_t z = seed + 0x9e3779b97f4a7c15ULL;
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  z ^= z >> 31;
  return static_cast<int>(z % 4);
}

}  // namespace veloce::harness
