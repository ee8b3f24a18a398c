// The path loops' instrumentation as a compile-time policy, a loop's
// template parameter: Uninstrumented (the plain render) compiles to
// nothing; Instrumented records the rays and tallies the path lengths that
// PathInstruments asks for. A loop reaches it per ray through record() and
// per path through its PathRadiance's tally. Internal to core/.
#pragma once

#include "integrator/integrator.h"

#include <array>
#include <cstdint>

namespace pv::path {

struct Uninstrumented {
  static constexpr bool kCounts = false;
  struct Tally {
    void add(int /*k*/, const vec3& /*contribution*/) {}
    void ended(std::array<uint64_t, kPathLengthBins> PathLengthStats::* /*counter*/, int /*k*/) {}
    void alive(int /*k*/) {}
  };
  explicit Uninstrumented(const PathInstruments& /*instruments*/) {}
  void record(const Ray& /*ray*/, bool /*shadow*/) const {}
  Tally tally(size_t /*path*/) const { return {}; }
};

struct Instrumented {
  static constexpr bool kCounts = true;
  // One path's share of the tally (none: null).
  struct Tally {
    PathLengthTally* tally = nullptr;
    void add(int k, const vec3& contribution) {
      if (tally) tally->add(k, contribution);
    }
    void ended(std::array<uint64_t, kPathLengthBins> PathLengthStats::*counter, int k) {
      if (tally) ++(tally->stats->*counter)[size_t(path_length_bin(k))];
    }
    void alive(int k) {
      if (tally && k < kPathLengthBins) ++tally->stats->alive[size_t(k)];
    }
  };
  explicit Instrumented(const PathInstruments& instruments) : rays(instruments.rays), tallies(instruments.tallies) {}
  void record(const Ray& ray, bool shadow) const {
    if (rays) rays->push_back({ray, shadow});
  }
  Tally tally(size_t path) const { return {tallies ? tallies + path : nullptr}; }

  RayRecord* rays;
  PathLengthTally* tallies;
};

// A path's estimate so far, and with an Instrumented policy its share of
// the path-length tally.
template <class Instruments>
struct PathRadiance {
  vec3 radiance{0.0f};
  [[no_unique_address]] typename Instruments::Tally tally{};
  // Adds a contribution of path length k.
  [[gnu::always_inline]] void add(int k, const vec3& contribution) {
    radiance += contribution;
    tally.add(k, contribution);
  }
  // Counts where the path ends, at length k.
  void ended(std::array<uint64_t, kPathLengthBins> PathLengthStats::*counter, int k) { tally.ended(counter, k); }
  // The path is alive at length k (its ray after k reflections is traced).
  void alive(int k) { tally.alive(k); }
  // A light sample's shadow ray came back; beta is the throughput at its
  // vertex. A blocked one adds beta * 0 (zero_light_sample), selected
  // before the product rather than branched on.
  void add_light_sample(int bounce, const vec3& beta, const vec3& contribution, bool blocked) {
    add(bounce + 1, beta * (blocked ? vec3(0.0f) : contribution));
  }
};

}  // namespace pv::path
