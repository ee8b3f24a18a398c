// The instruction sets the SIMD lane kernels (lambert_lanes.cpp,
// sobol_lanes.cpp) are built for, GCC's x86-64 levels: SSE2; AVX2 and FMA;
// AVX-512. Each kernel is compiled once per level and the caller picks one:
// best_lane_isa(), the best this machine runs unless the environment
// variable PATHVIEW_ISA caps it, or any lower one in the tests, which run
// each against the scalar code.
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

#include <atomic>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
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

// The best level this CPU runs.
inline LaneIsa cpu_lane_isa() {
  static const LaneIsa best = cpu_has_x86_64_v4()   ? LaneIsa::x86_64_v4
                              : cpu_has_x86_64_v3() ? LaneIsa::x86_64_v3
                                                    : LaneIsa::x86_64;
  return best;
}

// The names PATHVIEW_ISA takes, by level: `scalar` is baseline x86-64,
// where the batch loop's passes are scalar (path_lanes_available).
inline const char* lane_isa_name(LaneIsa isa) {
  switch (isa) {
    case LaneIsa::x86_64: return "scalar";
    case LaneIsa::x86_64_v3: return "avx2";
    case LaneIsa::x86_64_v4: return "avx512";
  }
  return "?";
}

// The level PATHVIEW_ISA's value asks for, on a CPU whose best is `cpu`:
// unset or empty, the CPU's best; else the level named, which caps every
// kernel of this file's levels (to measure or test a lower one). A level
// the CPU lacks is an error, not a quiet fallback: a measurement forced to
// one variant must not report another under its name.
struct LaneIsaChoice {
  LaneIsa isa;
  std::string error;  // empty when the value is usable
};
inline LaneIsaChoice choose_lane_isa(const char* value, LaneIsa cpu) {
  if (!value || !*value) return {cpu, {}};
  for (LaneIsa isa : {LaneIsa::x86_64, LaneIsa::x86_64_v3, LaneIsa::x86_64_v4}) {
    if (std::strcmp(value, lane_isa_name(isa)) != 0) continue;
    if (isa > cpu)
      return {cpu, std::string("PATHVIEW_ISA=") + value + ": this CPU lacks it (its best is " + lane_isa_name(cpu) + ")"};
    return {isa, {}};
  }
  return {cpu, std::string("PATHVIEW_ISA=") + value + ": expected scalar, avx2 or avx512"};
}

// The level the kernels run at: chosen by PATHVIEW_ISA once, at the first
// call (main makes it, so that a bad value stops the program with exit
// status 2 before it starts work), then changed only by set_lane_isa.
inline std::atomic<LaneIsa>& lane_isa_in_use() {
  static std::atomic<LaneIsa> isa{[] {
    const LaneIsaChoice choice = choose_lane_isa(std::getenv("PATHVIEW_ISA"), cpu_lane_isa());
    if (!choice.error.empty()) {
      std::fprintf(stderr, "pathview: error: %s\n", choice.error.c_str());
      std::exit(2);
    }
    return choice.isa;
  }()};
  return isa;
}
inline LaneIsa best_lane_isa() { return lane_isa_in_use().load(std::memory_order_relaxed); }
// Runs the kernels at `isa` (one the CPU runs) from now on and returns the
// level before: the tests render at each level in turn.
inline LaneIsa set_lane_isa(LaneIsa isa) { return lane_isa_in_use().exchange(isa, std::memory_order_relaxed); }

// Every level this CPU runs, lowest first (whatever PATHVIEW_ISA says).
inline std::vector<LaneIsa> runnable_lane_isas() {
  std::vector<LaneIsa> isas = {LaneIsa::x86_64};
  if (cpu_lane_isa() >= LaneIsa::x86_64_v3) isas.push_back(LaneIsa::x86_64_v3);
  if (cpu_lane_isa() >= LaneIsa::x86_64_v4) isas.push_back(LaneIsa::x86_64_v4);
  return isas;
}

}  // namespace pv
