// Helpers for the GUI tests: run `pathview view --script` under Xvfb (Mesa)
// and read back what it wrote (PNG screenshots, dump-state JSON).
#pragma once

#include "test_util.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <stb_image.h>

#include <cstdint>
#include <cstdlib>
#include <optional>
#include <string>
#include <vector>

namespace pv::test {

struct Rgb8Image {
  int width = 0, height = 0;
  std::vector<uint8_t> rgb;
  glm::ivec3 at(int x, int y) const {
    const size_t i = 3 * (size_t(y) * size_t(width) + size_t(x));
    return {rgb[i], rgb[i + 1], rgb[i + 2]};
  }
};

// An empty image (width 0) when the file is missing or not an image.
inline Rgb8Image load_png(const std::string& path) {
  Rgb8Image img;
  int channels = 0;
  uint8_t* data = stbi_load(path.c_str(), &img.width, &img.height, &channels, 3);
  if (!data) return img;
  img.rgb.assign(data, data + size_t(img.width) * size_t(img.height) * 3);
  stbi_image_free(data);
  return img;
}

// null when the file is missing or unreadable; discarded (is_discarded()) when malformed.
inline nlohmann::json load_json(const std::string& path) {
  const std::optional<std::string> text = read_file(path);
  if (!text) return nullptr;
  return nlohmann::json::parse(*text, nullptr, /*allow_exceptions=*/false);
}

inline bool have_xvfb() { return std::system("command -v xvfb-run >/dev/null 2>&1") == 0; }

// Runs `pathview WORDS --script SCRIPT` under Xvfb, the script written into
// dir as script.txt. Under ASan, LeakSanitizer is off for the viewer process
// only: the blocks it reports there were allocated by the Mesa/X11 driver,
// which is unloaded before the leak check runs, so no suppression can name
// them (frames show as "<unknown module>"). Every other test keeps leak
// checking, and GuiSoak bounds the viewer's resident memory. The X authority
// file lives in dir (-f): with its own temporary folder, xvfb-run now and then
// failed to remove it after the viewer had exited (status 5, "problem while
// cleaning up temporary directory", seen with tests running two at a time)
// and left its Xvfb server running.
inline CommandResult run_pathview_with_script(const TempDir& dir, const std::string& script, const std::string& words) {
  const std::string path = dir.write("script.txt", script);
  const std::string auth = (dir.path() / "Xauthority").string();
  return run_command("ASAN_OPTIONS=\"${ASAN_OPTIONS:+$ASAN_OPTIONS:}detect_leaks=0\" "
                     "xvfb-run -a -f " + auth + " -s \"-screen 0 1280x800x24\" " + pathview_exe() + " " + words +
                     " --script " + path);
}

// Runs `pathview view` at width x height with `script` (on the Cornell box
// unless args name a scene).
inline CommandResult run_viewer(const TempDir& dir, const std::string& script, int width, int height,
                                const std::string& args = "") {
  return run_pathview_with_script(
      dir, script, "view --width " + std::to_string(width) + " --height " + std::to_string(height) + " " + args);
}

}  // namespace pv::test

#define REQUIRE_XVFB() \
  if (!::pv::test::have_xvfb()) GTEST_SKIP() << "xvfb-run is not installed"
