// The instruction sets the SIMD lane kernels (lambert_lanes.cpp,
// sobol_lanes.cpp) are built for, GCC's x86-64 levels: SSE2; AVX2 and FMA;
// AVX-512. Each kernel is compiled once per level and the caller picks one:
// the best this machine runs, or any lower one in the tests, which run each
// against the scalar code.
#pragma once

#include <vector>

namespace pv {

enum class LaneIsa { x86_64, x86_64_v3, x86_64_v4 };

inline LaneIsa best_lane_isa() {
  static const LaneIsa best = __builtin_cpu_supports("x86-64-v4")   ? LaneIsa::x86_64_v4
                              : __builtin_cpu_supports("x86-64-v3") ? LaneIsa::x86_64_v3
                                                                    : LaneIsa::x86_64;
  return best;
}

// Every level this machine runs, lowest first.
inline std::vector<LaneIsa> runnable_lane_isas() {
  std::vector<LaneIsa> isas = {LaneIsa::x86_64};
  if (best_lane_isa() >= LaneIsa::x86_64_v3) isas.push_back(LaneIsa::x86_64_v3);
  if (best_lane_isa() >= LaneIsa::x86_64_v4) isas.push_back(LaneIsa::x86_64_v4);
  return isas;
}

}  // namespace pv
