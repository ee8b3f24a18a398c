#include "render/stop_rule.h"

#include <algorithm>

namespace pv {

const char* to_string(StopReason r) {
  switch (r) {
    case StopReason::spp: return "spp";
    case StopReason::target_error: return "target_error";
    case StopReason::time: return "time";
  }
  return "?";
}

std::optional<StopReason> stop_reason(const StopCriteria& c, uint64_t spp, double seconds, double error) {
  if (c.needs_error() && error >= 0.0 && error <= c.target_error) return StopReason::target_error;
  if (c.seconds > 0.0 && seconds >= c.seconds) return StopReason::time;
  if (spp >= c.max_spp) return StopReason::spp;
  return std::nullopt;
}

StopProgress stop_progress(const StopCriteria& c, uint64_t spp, double seconds, double error) {
  StopProgress p{c.max_spp > 0 ? std::min(1.0, double(spp) / double(c.max_spp)) : 1.0, StopReason::spp};
  if (c.seconds > 0.0) {
    const double f = std::min(1.0, seconds / c.seconds);
    if (f > p.fraction) p = {f, StopReason::time};
  }
  if (c.needs_error()) {
    // Unknown (below 2 spp): the goal to show, with nothing done yet.
    if (!(error > 0.0)) return {error == 0.0 ? 1.0 : 0.0, StopReason::target_error};
    const double r = c.target_error / error, f = std::min(1.0, r * r);
    if (f > p.fraction) p = {f, StopReason::target_error};
  }
  return p;
}

}  // namespace pv
