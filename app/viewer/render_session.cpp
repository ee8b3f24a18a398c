#include "render_session.h"

#include "film/error_estimate.h"
#include "render/stop_rule.h"

#include <algorithm>
#include <chrono>
#include <limits>

namespace pv {

namespace {

using Clock = std::chrono::steady_clock;
// Snapshots are handed over at most this often (the display refresh).
constexpr auto kPublishInterval = std::chrono::milliseconds(16);

SideFrame copy_side(const Renderer& r) {
  const Film& film = r.film();
  SideFrame s;
  s.light_sampling = r.settings().light_sampling;
  s.light_sampling_active = r.light_sampling();
  s.width = film.width();
  s.height = film.height();
  s.sums = film.weighted_sums();
  for (const vec4& sum : s.sums) s.max_weight = std::max(s.max_weight, sum.w);
  // The heatmap and the number from one map: the number is its mean.
  s.pixel_relmse = relmse_map(film);
  const ErrorEstimate e = error_from_map(s.pixel_relmse);
  s.error = e.relative_error;
  s.relmse = e.relmse;
  s.stats = r.stats();
  if (r.collects_path_length_stats()) {
    s.path_lengths = r.path_length_stats();
    s.path_lengths_from = r.path_length_stats_from();
  }
  return s;
}

}  // namespace

bool same_settings(const RenderSettings& a, const RenderSettings& b) { return a == b; }

bool same_job(const RenderJob& a, const RenderJob& b) {
  // In the split view the sides' modes replace the main one: changing that
  // (N) need not restart them.
  RenderSettings sb = b.settings;
  if (a.compare && b.compare) sb.light_sampling = a.settings.light_sampling;
  return a.scene == b.scene && same_settings(a.settings, sb) && a.camera == b.camera && a.compare == b.compare &&
         (!a.compare || (a.compare_left == b.compare_left && a.compare_right == b.compare_right)) && a.preview == b.preview;
}

uint64_t SessionFrame::spp() const {
  uint64_t n = sides.empty() ? 0 : UINT64_MAX;
  for (const SideFrame& s : sides) n = std::min(n, s.stats.passes);
  return n;
}

const char* to_string(SessionState s) {
  switch (s) {
    case SessionState::idle: return "idle";
    case SessionState::rendering: return "rendering";
    case SessionState::paused: return "paused";
    case SessionState::finished: return "finished";
  }
  return "?";
}

RenderSession::RenderSession(std::function<void()> on_change)
    : on_change_(std::move(on_change)), worker_([this] { run(); }) {}

RenderSession::~RenderSession() {
  {
    std::lock_guard lock(mutex_);
    quit_ = true;
    stop_pass_ = true;
  }
  wake_.notify_all();
  worker_.join();
}

void RenderSession::start(RenderJob job) {
  {
    std::lock_guard lock(mutex_);
    pending_ = std::move(job);
    ++generation_;
    stop_pass_ = true;
  }
  wake_.notify_all();
}

void RenderSession::set_paused(bool paused) {
  {
    std::lock_guard lock(mutex_);
    if (paused_ == paused) return;
    paused_ = paused;
    if (paused) stop_pass_ = true;
  }
  wake_.notify_all();
}

void RenderSession::set_stop_rule(const StopRule& rule) {
  {
    std::lock_guard lock(mutex_);
    rule_ = rule;
  }
  wake_.notify_all();
}

void RenderSession::set_path_length_stats(bool on) {
  std::lock_guard lock(mutex_);
  path_lengths_ = on;  // read before the next pass; a pass under way goes on
}

std::shared_ptr<const SessionFrame> RenderSession::latest() const {
  std::lock_guard lock(mutex_);
  return frame_;
}

uint64_t RenderSession::generation() const {
  std::lock_guard lock(mutex_);
  return generation_;
}

SessionState RenderSession::state() const {
  std::lock_guard lock(mutex_);
  return state_;
}

bool RenderSession::side_done(const Renderer& r) const {
  // The viewer's rules are render's spp and time rules (core/render/stop_rule.h).
  StopCriteria c{std::numeric_limits<uint64_t>::max(), 0.0, 0.0};
  if (rule_.kind == StopRule::Kind::at_spp) c.max_spp = uint64_t(std::max(rule_.target_spp, 1));
  if (rule_.kind == StopRule::Kind::at_time) c.seconds = rule_.target_seconds;
  return stop_reason(c, r.stats().passes, r.stats().seconds, -1.0).has_value();
}

std::shared_ptr<SessionFrame> RenderSession::snapshot(const std::vector<std::unique_ptr<Renderer>>& renderers,
                                                      const RenderJob& job, uint64_t generation,
                                                      std::vector<std::vector<ConvergencePoint>>& convergence) {
  auto frame = std::make_shared<SessionFrame>();
  frame->generation = generation;
  frame->preview = job.preview;
  frame->settings = job.settings;
  frame->camera = job.camera;
  for (size_t i = 0; i < renderers.size(); ++i) {
    SideFrame side = copy_side(*renderers[i]);
    // Keep the plot short: a new point only when time grew by 2%.
    auto& points = convergence[i];
    if (side.error > 0.0 && side.stats.seconds > 0.0 &&
        (points.empty() || side.stats.seconds > points.back().seconds * 1.02))
      points.push_back({side.stats.seconds, side.error});
    side.convergence = points;
    frame->sides.push_back(std::move(side));
  }
  return frame;
}

void RenderSession::run() {
  RenderJob job;
  uint64_t generation = 0;
  std::vector<std::unique_ptr<Renderer>> renderers;
  std::vector<std::vector<ConvergencePoint>> convergence;
  bool unpublished = false;
  auto last_publish = Clock::now();
  SessionState announced = SessionState::idle;  // the state on_change last told of

  auto notify = [&] {
    if (on_change_) on_change_();
  };
  auto publish = [&] {
    auto frame = snapshot(renderers, job, generation, convergence);
    {
      std::lock_guard lock(mutex_);
      frame->serial = ++serial_;
      frame_ = std::move(frame);
    }
    unpublished = false;
    last_publish = Clock::now();
    notify();
  };

  for (;;) {
    // Decide under the lock what to do next; the pass itself runs unlocked.
    bool rebuild = false;
    bool publish_now = false;
    bool count_lengths = false;
    Renderer* next = nullptr;
    {
      std::unique_lock lock(mutex_);
      for (;;) {
        stop_pass_ = false;  // every reason to stop is read below
        if (quit_) return;
        if (pending_) {
          job = std::move(*pending_);
          pending_.reset();
          generation = generation_;
          rebuild = true;
          state_ = SessionState::rendering;
          break;
        }
        for (auto& r : renderers)
          if (!side_done(*r) && (!next || r->stats().passes < next->stats().passes)) next = r.get();
        if (!renderers.empty() && !paused_ && next) {
          state_ = SessionState::rendering;
          break;
        }
        next = nullptr;
        if (unpublished) {
          publish_now = true;
          break;
        }
        state_ = renderers.empty() ? SessionState::idle : paused_ ? SessionState::paused : SessionState::finished;
        // The window learns of the new state before this thread sleeps on it;
        // unlocked, anything may have changed, so decide again.
        if (state_ != announced) {
          announced = state_;
          lock.unlock();
          notify();
          lock.lock();
          continue;
        }
        wake_.wait(lock);
      }
      count_lengths = path_lengths_;
      if (state_ != announced) {
        announced = state_;
        lock.unlock();
        notify();
      }
    }

    if (rebuild) {
      renderers.clear();
      convergence.clear();
      // The viewer reads an environment map before it starts a job, so this
      // only fails if the file changed in between: then render without it.
      const auto make_renderer = [&](RenderSettings s) {
        std::unique_ptr<Renderer> r;
        try {
          r = std::make_unique<Renderer>(job.scene, s, job.camera);
        } catch (const EnvironmentError&) {
          s.env_kind = EnvironmentKind::constant;
          r = std::make_unique<Renderer>(job.scene, s, job.camera);
        }
        return r;
      };
      if (job.compare) {
        for (LightSampling mode : {job.compare_left, job.compare_right}) {
          RenderSettings s = job.settings;
          s.light_sampling = mode;
          renderers.push_back(make_renderer(s));
        }
      } else {
        renderers.push_back(make_renderer(job.settings));
      }
      convergence.resize(renderers.size());
      unpublished = false;
      continue;
    }
    if (publish_now) {
      publish();
      continue;
    }

    // Only between passes, and only the first side: the panel charts that one.
    for (size_t i = 0; i < renderers.size(); ++i) renderers[i]->set_path_length_stats(count_lengths && i == 0);
    const RenderStats pass = next->render_pass(&stop_pass_);
    if (pass.passes == 0) continue;  // aborted: something changed
    unpublished = true;
    // Hand over at display rate; the last pass before a stop is handed over
    // by the idle branch above.
    if (Clock::now() - last_publish >= kPublishInterval) publish();
  }
}

}  // namespace pv
