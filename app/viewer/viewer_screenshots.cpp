// The screenshot queue: the displayed frame, written in the background one
// request at a time (PNG, EXR and JSON sidecar).
#include "viewer_internal.h"

#include "view_image.h"

#include <exception>

namespace pv {

void Viewer::request_screenshot(const std::string& target) {
  if (!shown_ || shown_->sides.empty()) {
    log("nothing to save yet: no pass has finished", true);
    return;
  }
  screenshot_queue_.push_back({shown_, display_options(), target});
}

void Viewer::poll_screenshots() {
  if (is_ready(screenshot_writing_)) {
    const ScreenshotResult r = screenshot_writing_.get();
    if (r.ok()) {
      screenshots_.push_back(r.paths.png);
      log("saved " + r.paths.png + " (+ .exr, .json)");
    } else if (script_waiting_screenshot_) {
      script_failed(r.error);
    } else {
      log(r.error, true);
    }
  }
  if (!screenshot_writing_.valid() && !screenshot_queue_.empty()) {
    // One at a time, so that automatic numbers never collide.
    ScreenshotRequest req = std::move(screenshot_queue_.front());
    screenshot_queue_.pop_front();
    const std::string scene = scene_.path;
    screenshot_writing_ = std::async(std::launch::async, [req = std::move(req), scene] {
      ScreenshotResult r;
      try {
        r.paths = screenshot_paths(req.target, std::chrono::system_clock::now());
      } catch (const std::exception& e) {
        r.error = std::string("cannot save screenshot: ") + e.what();
        return r;
      }
      const ViewImage image = make_view_image(*req.frame, req.display);
      return write_screenshot(r.paths, image, screenshot_sidecar(*req.frame, scene, req.display, r.paths));
    });
  }
}

}  // namespace pv
