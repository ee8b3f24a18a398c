// The instruction sets the SIMD lane kernels (lambert_lanes.cpp,
// sobol_lanes.cpp) are built for, GCC's x86-64 levels: SSE2; AVX2 and FMA;
// AVX-512. Each kernel is compiled once per level and the caller picks one:
// the best this machine runs, or any lower one in the tests, which run each
// against the scalar code.
#pragma once

// A function built twice, for AVX2 and for any x86-64, the loader picking one
// (target_clones: an ifunc whose resolver runs before main). Built once
// under ThreadSanitizer, whose instrumented resolver would run before its
// runtime is up (a crash before main), and with clang, which (version 14)
// gives an inline function's resolver a strong definition in every object
// file, so that they clash at link time.
#if defined(__SANITIZE_THREAD__) || defined(__clang__)
#define PV_CLONES_AVX2
#elif defined(__has_feature)
#if __has_feature(thread_sanitizer)
#define PV_CLONES_AVX2
#endif
#endif
#ifndef PV_CLONES_AVX2
#define PV_CLONES_AVX2 gnu::target_clones("avx2", "default")
#endif

// Before a loop whose iterations do not depend on each other through
// memory, so that it is vectorised without a run-time overlap check: GCC's
// ivdep, clang's assume_safety (clang warns of GCC's pragma as unknown).
#if defined(__clang__)
#define PV_IVDEP _Pragma("clang loop vectorize(assume_safety)")
#else
#define PV_IVDEP _Pragma("GCC ivdep")
#endif

#include <vector>

namespace pv {

enum class LaneIsa { x86_64, x86_64_v3, x86_64_v4 };

// The levels by their features, which GCC and clang both name (clang has no
// "x86-64-vN" in __builtin_cpu_supports). v3's F16C, LZCNT and MOVBE come
// with every CPU that has the four tested here.
inline bool cpu_has_x86_64_v3() {
  return __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma") && __builtin_cpu_supports("bmi") &&
         __builtin_cpu_supports("bmi2");
}
inline bool cpu_has_x86_64_v4() {
  return cpu_has_x86_64_v3() && __builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512bw") &&
         __builtin_cpu_supports("avx512cd") && __builtin_cpu_supports("avx512dq") &&
         __builtin_cpu_supports("avx512vl");
}

inline LaneIsa best_lane_isa() {
  static const LaneIsa best = cpu_has_x86_64_v4()   ? LaneIsa::x86_64_v4
                              : cpu_has_x86_64_v3() ? LaneIsa::x86_64_v3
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
