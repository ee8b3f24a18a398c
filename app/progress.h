// A one-line progress bar on stderr: done/total, elapsed, estimated time left.
#pragma once

#include <chrono>
#include <string>

namespace pv {

class ProgressBar {
 public:
  // `unit` names what done/total count.
  ProgressBar(std::string label, long total, std::string unit = "spp");
  // Redraws at most ~10 times a second (always on the final step).
  void update(long done);
  // The same for a goal that is not a count: `fraction` done in [0, 1],
  // shown with `counts` in place of done/total (e.g. "12.0s/60s").
  void update(double fraction, const std::string& counts);
  // Ends the line.
  void finish();

 private:
  std::string label_;
  long total_;
  std::string unit_;
  bool tty_;
  std::chrono::steady_clock::time_point start_, last_draw_;
  bool drawn_ = false;
};

std::string format_duration(double seconds);

}  // namespace pv
