#include "varen/tools/simulator/synth_random.h"

#include <cmath>

namespace varen::tools {
namespace {

std::uint64_t mix(std::uint64_t z) {
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  return z ^ (z >> 31);
}

}  // namespace

SynthRandom::SynthRandom(std::uint64_t seed, std::initializer_list<std::uint64_t> keys) : state_(mix(seed)) {
  for (std::uint64_t key : keys) state_ = mix(state_ ^ mix(key + 0x9e3779b97f4a7c15ULL));
}

std::uint64_t SynthRandom::next_u64() {
  state_ += 0x9e3779b97f4a7c15ULL;
  return mix(state_);
}

double SynthRandom::uniform() { return static_cast<double>(next_u64() >> 11) * 0x1.0p-53; }

std::uint64_t SynthRandom::below(std::uint64_t n) { return n == 0 ? 0 : next_u64() % n; }

double SynthRandom::normal() {
  const double u1 = 1.0 - uniform();  // (0, 1]: the log stays finite.
  const double u2 = uniform();
  return std::sqrt(-2.0 * std::log(u1)) * std::cos(6.283185307179586 * u2);
}

}  // namespace varen::tools
