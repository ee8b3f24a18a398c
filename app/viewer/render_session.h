// The render session: a worker thread that runs Renderer passes and hands
// finished passes to the window as immutable snapshots. The window thread never
// waits on a pass: start() and the setters only flag the worker (the `stop`
// flag aborts the pass in flight) and return; latest() returns the newest
// snapshot. All shared state is behind one mutex plus the atomic stop flag.
#pragma once

#include "render/renderer.h"
#include "view_params.h"

#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <thread>
#include <vector>

namespace pv {

// What to render. Any difference from the running job restarts accumulation.
struct RenderJob {
  std::shared_ptr<const PreparedScene> scene;
  RenderSettings settings;  // valid (validate()), resolution included
  CameraSpec camera;        // valid
  // Split view: two renderers, one per light-sampling mode (left, right).
  bool compare = false;
  LightSampling compare_left = LightSampling::bsdf, compare_right = LightSampling::mis;
  bool preview = false;     // a reduced-resolution job while the camera moves
};
bool same_job(const RenderJob& a, const RenderJob& b);
bool same_settings(const RenderSettings& a, const RenderSettings& b);

// One point of the convergence plot.
struct ConvergencePoint {
  double seconds = 0.0;
  double error = 0.0;  // relative error (error_estimate.h)
};

// One renderer's accumulation, copied out of its Film.
struct SideFrame {
  LightSampling light_sampling = LightSampling::mis;         // the setting of this side
  LightSampling light_sampling_active = LightSampling::mis;  // what was used (bsdf without emitters)
  int width = 0, height = 0;
  std::vector<vec4> sums;            // (sum w L, sum w), row-major from the top
  std::vector<float> pixel_relmse;   // relmse_map: per-pixel relMSE (the heatmap); < 0 undefined
  float max_weight = 0.0f;           // max sum w, normalises the weight view
  RenderStats stats;
  // Energy and path ends by length (the panel's charts), counted only while
  // asked for (set_path_length_stats), on the first side: none when not.
  std::optional<PathLengthStats> path_lengths;
  RenderStats path_lengths_from;     // stats when the count began (zero: the whole image)
  double error = -1.0;               // relative error, sqrt(relmse); < 0 unknown
  double relmse = -1.0;              // the mean of pixel_relmse (error_from_map); < 0 unknown
  std::vector<ConvergencePoint> convergence;
};

// A snapshot handed from the worker to the window.
struct SessionFrame {
  uint64_t generation = 0;  // of the job (start() count)
  uint64_t serial = 0;      // increases with every snapshot
  bool preview = false;
  RenderSettings settings;
  CameraSpec camera;
  std::vector<SideFrame> sides;  // one; two when comparing (left, right)
  uint64_t spp() const;          // smallest spp over the sides
};

enum class SessionState { idle, rendering, paused, finished };
const char* to_string(SessionState s);

class RenderSession {
 public:
  // on_change, if set, is called on the worker thread after every snapshot
  // handed over and every change of state(), so that a window can sleep
  // until there is something new to show.
  explicit RenderSession(std::function<void()> on_change = {});
  ~RenderSession();
  RenderSession(const RenderSession&) = delete;
  RenderSession& operator=(const RenderSession&) = delete;

  // Restarts accumulation with a new job; returns at once.
  void start(RenderJob job);
  void set_paused(bool paused);
  void set_stop_rule(const StopRule& rule);
  // Whether the first side counts path lengths, from its next pass on
  // (Renderer::set_path_length_stats): no restart, the image is unchanged.
  // Off by default; a new job starts counting at once if on.
  void set_path_length_stats(bool on);

  // The newest snapshot (null before the first pass of the first job).
  std::shared_ptr<const SessionFrame> latest() const;
  uint64_t generation() const;  // of the last start()
  SessionState state() const;

 private:
  void run();
  bool side_done(const Renderer& r) const;  // needs mutex_
  std::shared_ptr<SessionFrame> snapshot(const std::vector<std::unique_ptr<Renderer>>& renderers, const RenderJob& job,
                                         uint64_t generation, std::vector<std::vector<ConvergencePoint>>& convergence);

  mutable std::mutex mutex_;
  std::condition_variable wake_;
  std::atomic<bool> stop_pass_{false};
  // Guarded by mutex_.
  std::optional<RenderJob> pending_;
  uint64_t generation_ = 0;
  bool paused_ = false;
  bool quit_ = false;
  bool path_lengths_ = false;
  StopRule rule_;
  SessionState state_ = SessionState::idle;
  std::shared_ptr<const SessionFrame> frame_;
  uint64_t serial_ = 0;
  const std::function<void()> on_change_;

  std::thread worker_;  // last: starts after everything above is built
};

}  // namespace pv
