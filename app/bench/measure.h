// Small measuring vocabulary shared by the bench parts: medians, a stopwatch,
// resident memory, rates.
#pragma once

#include <chrono>
#include <cstdint>
#include <vector>

namespace pv::bench {

// Median of the values (the mean of the middle two for an even count); 0 if empty.
double median(std::vector<double> values);

// Seconds since construction.
class Stopwatch {
 public:
  Stopwatch() : start_(std::chrono::steady_clock::now()) {}
  double seconds() const { return std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count(); }

 private:
  std::chrono::steady_clock::time_point start_;
};

// Resident set size of this process in bytes (Linux /proc/self/statm); 0 if unknown.
uint64_t resident_bytes();

inline double per_second(double count, double seconds) { return seconds > 0.0 ? count / seconds : 0.0; }

}  // namespace pv::bench
