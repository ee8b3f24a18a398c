#include "convergence.h"

#include "progress.h"

#include <algorithm>
#include <cmath>

namespace pv::bench {
namespace {

// The next checkpoint after spp n: about 2^(1/2) further, so the checkpoints
// are evenly spaced on a log axis.
uint64_t next_checkpoint(uint64_t n) { return std::max<uint64_t>(n + 1, uint64_t(std::llround(double(n) * 1.41421356))); }

// Interpolates y(x) linearly in log x and log y (a power law between the points).
double lerp_log(double x, double x0, double x1, double y0, double y1) {
  if (!(x0 > 0.0 && x1 > 0.0 && y0 > 0.0 && y1 > 0.0 && x > 0.0) || x0 == x1) return y1;
  const double f = (std::log(x) - std::log(x0)) / (std::log(x1) - std::log(x0));
  return std::exp(std::log(y0) + f * (std::log(y1) - std::log(y0)));
}

Checkpoint make_checkpoint(const Renderer& r, const Image& reference) {
  const RenderStats& st = r.stats();
  return {st.passes, st.seconds, st.paths, st.extension_rays, st.shadow_rays,
          image_errors(r.film().mean_image(), reference.pixels)};
}

}  // namespace

ImageErrors image_errors(const std::vector<vec3>& image, const std::vector<vec3>& reference) {
  ImageErrors e;
  if (image.empty() || image.size() != reference.size()) return e;
  double se = 0.0, ae = 0.0;
  for (size_t i = 0; i < image.size(); ++i) {
    for (int c = 0; c < 3; ++c) {
      const double d = double(image[i][c]) - double(reference[i][c]);
      se += d * d;
      ae += std::abs(d);
    }
  }
  const double n = 3.0 * double(image.size());
  e.rmse = std::sqrt(se / n);
  e.relmse = relmse_against(image, reference);
  e.mae = ae / n;
  return e;
}

std::vector<ConvergenceRun> run_convergence(const ConvergenceRequest& req, std::shared_ptr<const PreparedScene> scene) {
  struct Live {
    ConvergenceRun run;
    std::unique_ptr<Renderer> renderer;
    uint64_t next_spp = 1;
    bool done = false;
  };
  std::vector<Live> live;
  for (const BenchConfig& c : req.configs)
    live.push_back({{c, {}}, std::make_unique<Renderer>(scene, c.settings, req.camera), 1, false});

  // Progress in percent of the total time budget.
  const long total = 100;
  const double budget = req.seconds_per_config * double(live.size());
  ProgressBar progress("convergence", total, "%");
  for (;;) {
    // Interleave: whichever configuration has rendered the least time goes next.
    Live* next = nullptr;
    for (Live& l : live)
      if (!l.done && (!next || l.renderer->stats().seconds < next->renderer->stats().seconds)) next = &l;
    if (!next) break;

    next->renderer->render_pass();
    const RenderStats& st = next->renderer->stats();
    const bool out_of_time = st.seconds >= req.seconds_per_config;
    if (st.passes >= next->next_spp || out_of_time) {
      next->run.checkpoints.push_back(make_checkpoint(*next->renderer, *req.reference));
      next->next_spp = next_checkpoint(st.passes);
    }
    next->done = out_of_time;

    double spent = 0.0;
    for (const Live& l : live) spent += std::min(l.renderer->stats().seconds, req.seconds_per_config);
    progress.update(std::min(total - 1, long(100.0 * spent / budget)));
  }
  progress.update(total);
  progress.finish();

  std::vector<ConvergenceRun> runs;
  for (Live& l : live) runs.push_back(std::move(l.run));
  return runs;
}

double relmse_at(const ConvergenceRun& run, double seconds) {
  const auto& c = run.checkpoints;
  if (c.empty()) return -1.0;
  if (c.size() == 1 || seconds <= c.front().seconds) return c.front().errors.relmse;
  size_t i = 1;
  while (i + 1 < c.size() && c[i].seconds < seconds) ++i;
  return lerp_log(seconds, c[i - 1].seconds, c[i].seconds, c[i - 1].errors.relmse, c[i].errors.relmse);
}

double time_to_relmse(const ConvergenceRun& run, double target) {
  const auto& c = run.checkpoints;
  for (size_t i = 0; i < c.size(); ++i) {
    if (c[i].errors.relmse > target) continue;
    if (i == 0) return c[0].seconds;
    return lerp_log(target, c[i - 1].errors.relmse, c[i].errors.relmse, c[i - 1].seconds, c[i].seconds);
  }
  return -1.0;
}

}  // namespace pv::bench
