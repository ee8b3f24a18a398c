#include "memory_check.h"

#include "film/film.h"

#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <string>

namespace pv {

namespace {

// Per pixel beside the film: the mean image (3 floats) and an encoder's
// float copy of it (tinyexr splits the channels, then compresses).
constexpr uint64_t kOutputBytesPerPixel = 2 * 3 * sizeof(float);
// An OBJ's text becomes positions, per-triangle data and Embree's BVH:
// rough bytes in memory per byte of file.
constexpr uint64_t kSceneBytesPerFileByte = 8;

std::optional<uint64_t> read_number(const std::string& path) {
  std::ifstream f(path);
  std::string word;
  if (!(f >> word) || word == "max") return std::nullopt;
  char* end = nullptr;
  const unsigned long long v = std::strtoull(word.c_str(), &end, 10);
  if (end == word.c_str() || *end) return std::nullopt;
  return uint64_t(v);
}

std::optional<uint64_t> mem_available() {
  std::ifstream meminfo("/proc/meminfo");
  for (std::string line; std::getline(meminfo, line);)
    if (line.rfind("MemAvailable:", 0) == 0) return uint64_t(std::strtoull(line.c_str() + 13, nullptr, 10)) * 1024u;
  return std::nullopt;
}

}  // namespace

std::optional<uint64_t> available_memory_bytes() {
  if (const char* limit = std::getenv("PATHVIEW_MEMORY_LIMIT_BYTES"); limit && *limit) {
    char* end = nullptr;
    const unsigned long long v = std::strtoull(limit, &end, 10);
    if (end != limit && !*end) return uint64_t(v);
  }
  std::optional<uint64_t> available = mem_available();
  const auto cgroup_max = read_number("/sys/fs/cgroup/memory.max");
  const auto cgroup_used = read_number("/sys/fs/cgroup/memory.current");
  if (cgroup_max && cgroup_used) {
    const uint64_t left = *cgroup_used < *cgroup_max ? *cgroup_max - *cgroup_used : 0;
    if (!available || left < *available) available = left;
  }
  return available;
}

RenderMemory estimate_render_memory(int width, int height, int sides, bool with_outputs, uint64_t scene_file_bytes) {
  RenderMemory m;
  m.film = uint64_t(sides) * film_bytes(width, height);
  if (with_outputs) m.outputs = uint64_t(width) * uint64_t(height) * kOutputBytesPerPixel;
  m.scene = scene_file_bytes * kSceneBytesPerFileByte;
  return m;
}

std::optional<std::string> check_render_memory(int width, int height, const RenderMemory& need) {
  const auto available = available_memory_bytes();
  if (!available || need.total() <= *available) return std::nullopt;
  std::string parts = "film " + format_bytes(need.film);
  if (need.outputs) parts += ", output image " + format_bytes(need.outputs);
  if (need.scene) parts += ", scene about " + format_bytes(need.scene);
  return "a " + std::to_string(width) + " x " + std::to_string(height) + " image needs " + format_bytes(need.total()) +
         " (" + parts + ") but " + format_bytes(*available) + " is available";
}

std::string format_bytes(uint64_t bytes) {
  static const char* const kUnits[] = {"B", "KiB", "MiB", "GiB", "TiB"};
  double v = double(bytes);
  int unit = 0;
  while (v >= 1024.0 && unit < 4) {
    v /= 1024.0;
    ++unit;
  }
  char buf[32];
  if (unit == 0) std::snprintf(buf, sizeof buf, "%llu B", (unsigned long long)bytes);
  else std::snprintf(buf, sizeof buf, "%.1f %s", v, kUnits[unit]);
  return buf;
}

}  // namespace pv
