#pragma once
// Wall time of a step for the `seconds` fields of results and reports. Timings only: nothing a
// step computes depends on them.

#include <chrono>

namespace varen::model {

class Stopwatch {
 public:
  // Seconds since the stopwatch was made (steady clock, so never negative).
  double seconds() const { return std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count(); }

 private:
  std::chrono::steady_clock::time_point start_ = std::chrono::steady_clock::now();
};

}  // namespace varen::model
