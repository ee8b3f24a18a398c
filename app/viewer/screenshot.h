// Screenshots: the displayed image as PNG, the linear image as EXR, and a JSON
// sidecar (settings, camera, spp, time, error). Automatic names are numbered
// and time-stamped and never replace an existing file; a failed write returns
// its reason instead of throwing.
#pragma once

#include "render_session.h"
#include "view_image.h"

#include <nlohmann/json.hpp>

#include <chrono>
#include <optional>
#include <string>
#include <vector>

namespace pv {

struct ScreenshotPaths {
  std::string png, exr, json;
};

// Where a screenshot goes. target: empty (the current folder), a folder (an
// existing one or a path ending in '/'), or a file name (".png" optional; the
// ".exr" and ".json" go next to it). Automatic names look like
// pathview-0007-20240521-143002.png, numbered one past the highest in the
// folder. Throws ImageError if the folder cannot be listed.
ScreenshotPaths screenshot_paths(const std::string& target, std::chrono::system_clock::time_point now);

// The sidecar: what produced the image.
nlohmann::json screenshot_sidecar(const SessionFrame& frame, const std::string& scene, const DisplayOptions& display,
                                  const ScreenshotPaths& paths);

struct ScreenshotResult {
  ScreenshotPaths paths;
  std::string error;  // empty on success
  bool ok() const { return error.empty(); }
};

// Writes all three files; never throws.
ScreenshotResult write_screenshot(const ScreenshotPaths& paths, const ViewImage& image, const nlohmann::json& sidecar);

// Writes 8-bit RGB (row 0 at the top) as PNG, atomically. Throws ImageError.
void write_png_rgb8(const std::string& path, int width, int height, const std::vector<uint8_t>& rgb);

}  // namespace pv
