#pragma once
// Random numbers for the simulator that give the same values on every platform and thread count:
// splitmix64 streams keyed by (seed, stream ids), with our own uniform and normal transforms
// (std:: distributions differ between standard libraries).

#include <cstdint>
#include <initializer_list>

namespace varen::tools {

class SynthRandom {
 public:
  // A stream determined by `seed` and any number of further keys (frame, pod, pixel, ...).
  explicit SynthRandom(std::uint64_t seed, std::initializer_list<std::uint64_t> keys = {});

  std::uint64_t next_u64();
  // Uniform in [0, 1).
  double uniform();
  double uniform(double low, double high) { return low + (high - low) * uniform(); }
  // Uniform integer in [0, n), n > 0.
  std::uint64_t below(std::uint64_t n);
  // Standard normal (Box-Muller).
  double normal();

 private:
  std::uint64_t state_;
};

}  // namespace varen::tools
