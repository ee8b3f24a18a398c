#include "screenshot.h"

#include "report.h"

#include <stb_image_write.h>

#include <cerrno>
#include <cstring>
#include <ctime>
#include <filesystem>
#include <regex>

#include <fcntl.h>
#include <unistd.h>

namespace pv {
namespace fs = std::filesystem;

namespace {

std::string timestamp(std::chrono::system_clock::time_point now) {
  const std::time_t t = std::chrono::system_clock::to_time_t(now);
  std::tm tm{};
  localtime_r(&t, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y%m%d-%H%M%S", &tm);
  return buf;
}

bool is_folder_target(const std::string& target) {
  if (target.empty() || target.back() == '/') return true;
  std::error_code ec;
  return fs::is_directory(target, ec);
}

ScreenshotPaths paths_from_base(const std::string& base) { return {base + ".png", base + ".exr", base + ".json"}; }

bool any_exists(const ScreenshotPaths& p) {
  std::error_code ec;
  return fs::exists(p.png, ec) || fs::exists(p.exr, ec) || fs::exists(p.json, ec);
}

// One past the highest "pathview-NNNN-" number in the folder (1 if none).
int next_number(const fs::path& folder) {
  static const std::regex pattern(R"(pathview-(\d+)-.*)");
  int highest = 0;
  std::error_code ec;
  if (!fs::exists(folder, ec)) return 1;
  for (const fs::directory_entry& e : fs::directory_iterator(folder, ec)) {
    std::smatch m;
    const std::string name = e.path().filename().string();
    if (std::regex_match(name, m, pattern) && m[1].length() < 9) highest = std::max(highest, std::stoi(m[1].str()));
  }
  if (ec) throw ImageError(folder.string() + ": cannot list the folder: " + ec.message());
  return highest + 1;
}

}  // namespace

ScreenshotPaths screenshot_paths(const std::string& target, std::chrono::system_clock::time_point now) {
  if (!is_folder_target(target)) {
    std::string base = target;
    if (fs::path(base).extension() == ".png") base.resize(base.size() - 4);
    return paths_from_base(base);
  }
  const fs::path folder = target.empty() ? fs::path(".") : fs::path(target);
  const std::string stamp = timestamp(now);
  for (int n = next_number(folder);; ++n) {
    char name[64];
    std::snprintf(name, sizeof name, "pathview-%04d-%s", n, stamp.c_str());
    ScreenshotPaths p = paths_from_base((folder / name).string());
    if (!any_exists(p)) return p;
  }
}

nlohmann::json screenshot_sidecar(const SessionFrame& frame, const std::string& scene, const DisplayOptions& display,
                                  const ScreenshotPaths& paths) {
  auto side_report = [&](const SideFrame& side) {
    RenderReport r;
    r.scene = scene;
    r.settings = frame.settings;
    r.settings.light_sampling = side.light_sampling;
    r.settings.width = side.width;
    r.settings.height = side.height;
    r.camera = frame.camera;
    r.stats = side.stats;
    r.light_sampling_active = side.light_sampling_active;
    r.error.relative_error = side.error;
    r.error.relmse = side.relmse;
    r.path_lengths = side.path_lengths;
    r.outputs = {paths.png, paths.exr};
    nlohmann::json j = to_json(r);
    // The count may cover only the passes since the chart opened.
    if (side.path_lengths) {
      j["path_lengths"]["counted_paths"] = side.stats.paths - side.path_lengths_from.paths;
      j["path_lengths"]["counted_from_spp"] = side.path_lengths_from.passes;
    }
    return j;
  };
  nlohmann::json j = frame.sides.size() == 1 ? side_report(frame.sides[0]) : nlohmann::json::object();
  if (frame.sides.size() > 1) {
    j["scene"] = scene;
    j["camera"] = to_json(frame.camera);
    j["compare"] = {{"split", display.split}, {"left", side_report(frame.sides[0])},
                        {"right", side_report(frame.sides[1])}};
    j["spp"] = frame.spp();
  }
  j["preview"] = frame.preview;
  j["display"] = {{"view", to_string(display.view)},
                  {"exposure", display.display.exposure},
                  {"tonemap", to_string(display.display.tonemap)}};
  j["png"] = paths.png;
  j["exr"] = paths.exr;
  return j;
}

void write_png_rgb8(const std::string& path, int width, int height, const std::vector<uint8_t>& rgb) {
  std::vector<uint8_t> encoded;
  auto sink = [](void* ctx, void* data, int size) {
    auto* v = static_cast<std::vector<uint8_t>*>(ctx);
    v->insert(v->end(), static_cast<uint8_t*>(data), static_cast<uint8_t*>(data) + size);
  };
  if (width <= 0 || height <= 0 || !stbi_write_png_to_func(sink, &encoded, width, height, 3, rgb.data(), width * 3))
    throw ImageError(path + ": cannot encode PNG");
  write_file_atomic(path, encoded.data(), encoded.size());
}

ScreenshotResult write_screenshot(const ScreenshotPaths& paths, const ViewImage& image, const nlohmann::json& sidecar) {
  ScreenshotResult result{paths, {}};
  // Claim the PNG name first so that a concurrent writer cannot take it.
  const int fd = ::open(paths.png.c_str(), O_WRONLY | O_CREAT | O_EXCL, 0644);
  if (fd < 0 && errno != EEXIST) {
    result.error = "cannot save screenshot " + paths.png + ": " + std::strerror(errno);
    return result;
  }
  if (fd >= 0) ::close(fd);
  bool wrote_exr = false;
  try {
    write_png_rgb8(paths.png, image.width, image.height, image.rgb);
    write_exr(paths.exr, image.linear);
    wrote_exr = true;
    const std::string text = sidecar.dump(2) + "\n";
    write_file_atomic(paths.json, text.data(), text.size());
  } catch (const std::exception& e) {
    result.error = std::string("cannot save screenshot: ") + e.what();
    // Leave no half screenshot behind (only files this call created).
    std::error_code ec;
    if (fd >= 0) {
      fs::remove(paths.png, ec);
      if (wrote_exr) fs::remove(paths.exr, ec);
    }
  }
  return result;
}

}  // namespace pv
