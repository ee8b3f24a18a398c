// When a progressive render stops: at a sample count, at a reference-free
// error (film/error_estimate.h) or after a render time, whichever comes
// first. Checked between passes only, so a rule and a seed give the same
// image for any thread count (the time rule excepted: it depends on speed).
#pragma once

#include <cstdint>
#include <optional>

namespace pv {

enum class StopReason { spp, target_error, time };
const char* to_string(StopReason r);

struct StopCriteria {
  uint64_t max_spp = 64;      // the upper bound: always set
  double target_error = 0.0;  // relative error (estimate_error().relative_error) to reach; 0 = none
  double seconds = 0.0;       // render time (passes' wall time) to reach; 0 = none
  bool needs_error() const { return target_error > 0.0; }
};

// The rule that stops the render after a pass that brought it to `spp`
// samples, `seconds` of render time and relative error `error` (< 0:
// unknown, as below 2 spp), or nothing. When several are met at once the
// error target is named first, then time, then spp.
std::optional<StopReason> stop_reason(const StopCriteria& c, uint64_t spp, double seconds, double error);

// How far the render is towards its nearest goal, in [0, 1], and which goal
// that is: spp / max_spp, seconds / target seconds, or for the error target
// (target / error)^2, the share of the samples it needs done if the error
// falls as 1/sqrt(spp); while the error is unknown, the error goal at 0.
struct StopProgress {
  double fraction = 0.0;
  StopReason goal = StopReason::spp;
};
StopProgress stop_progress(const StopCriteria& c, uint64_t spp, double seconds, double error);

}  // namespace pv
