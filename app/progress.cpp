#include "progress.h"

#include <unistd.h>

#include <algorithm>
#include <cstdio>

namespace pv {

std::string format_duration(double s) {
  char buf[32];
  if (s < 60.0) std::snprintf(buf, sizeof buf, "%.1fs", s);
  else if (s < 3600.0) std::snprintf(buf, sizeof buf, "%dm%02ds", int(s) / 60, int(s) % 60);
  else std::snprintf(buf, sizeof buf, "%dh%02dm", int(s) / 3600, (int(s) / 60) % 60);
  return buf;
}

ProgressBar::ProgressBar(std::string label, long total, std::string unit)
    : label_(std::move(label)),
      total_(total > 0 ? total : 1),
      unit_(std::move(unit)),
      tty_(isatty(STDERR_FILENO)),
      start_(std::chrono::steady_clock::now()),
      last_draw_(start_) {}

void ProgressBar::update(long done) {
  update(double(done) / double(total_), std::to_string(done) + "/" + std::to_string(total_) + " " + unit_);
}

void ProgressBar::update(double frac, const std::string& counts) {
  const auto now = std::chrono::steady_clock::now();
  // A terminal redraws in place; a log gets a line every 10 seconds at most.
  const double min_interval = tty_ ? 0.1 : 10.0;
  if (frac < 1.0 && drawn_ && std::chrono::duration<double>(now - last_draw_).count() < min_interval) return;
  last_draw_ = now;
  drawn_ = true;
  const double elapsed = std::chrono::duration<double>(now - start_).count();
  frac = std::clamp(frac, 0.0, 1.0);
  const double left = frac > 0.0 ? elapsed * (1.0 - frac) / frac : 0.0;
  constexpr int kWidth = 30;
  const int filled = int(frac * kWidth + 0.5);
  std::string bar(size_t(filled), '#');
  bar.resize(kWidth, '.');
  std::fprintf(stderr, "%s%s [%s] %s  %s elapsed  %s left%s", tty_ ? "\r" : "", label_.c_str(), bar.c_str(),
               counts.c_str(), format_duration(elapsed).c_str(), frac > 0.0 ? format_duration(left).c_str() : "?",
               tty_ ? "   " : "\n");
  std::fflush(stderr);
}

void ProgressBar::finish() {
  if (tty_ && drawn_) std::fputc('\n', stderr);
}

}  // namespace pv
