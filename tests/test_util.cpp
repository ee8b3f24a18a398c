#include "test_util.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <map>
#include <sys/wait.h>

namespace pv::test {

void write_ppm(const std::string& path, int w, int h, const std::vector<glm::u8vec3>& px) {
  std::ofstream f(path, std::ios::binary);
  f << "P6\n" << w << " " << h << "\n255\n";
  f.write(reinterpret_cast<const char*>(px.data()), std::streamsize(px.size() * 3));
}

TempDir::~TempDir() {
  // A test may have taken the folder's own permissions away; ~ScratchDir then removes it.
  std::error_code ec;
  std::filesystem::permissions(path(), std::filesystem::perms::owner_all, std::filesystem::perm_options::add, ec);
}

std::string TempDir::write(const std::string& name, const std::string& text) const {
  const auto p = path() / name;
  std::ofstream(p, std::ios::binary) << text;
  return p.string();
}

void append_quad(std::vector<vec3>& positions, std::vector<uvec3>& triangles, std::vector<uint32_t>& mats,
                 const vec3& p0, const vec3& p1, const vec3& p2, const vec3& p3, uint32_t mat) {
  const auto base = static_cast<uint32_t>(positions.size());
  positions.insert(positions.end(), {p0, p1, p2, p3});
  triangles.push_back({base, base + 1, base + 2});
  triangles.push_back({base, base + 2, base + 3});
  mats.push_back(mat);
  mats.push_back(mat);
}

void append_icosphere(std::vector<vec3>& positions, std::vector<uvec3>& triangles, std::vector<uint32_t>& mats,
                      const vec3& center, float radius, int subdiv, uint32_t mat) {
  const float t = (1.0f + std::sqrt(5.0f)) / 2.0f;
  std::vector<vec3> v = {{-1, t, 0}, {1, t, 0}, {-1, -t, 0}, {1, -t, 0}, {0, -1, t}, {0, 1, t},
                         {0, -1, -t}, {0, 1, -t}, {t, 0, -1}, {t, 0, 1}, {-t, 0, -1}, {-t, 0, 1}};
  for (vec3& p : v) p = glm::normalize(p);
  std::vector<uvec3> f = {{0, 11, 5}, {0, 5, 1},  {0, 1, 7},   {0, 7, 10}, {0, 10, 11}, {1, 5, 9}, {5, 11, 4},
                          {11, 10, 2}, {10, 7, 6}, {7, 1, 8},  {3, 9, 4},  {3, 4, 2},   {3, 2, 6}, {3, 6, 8},
                          {3, 8, 9},  {4, 9, 5},  {2, 4, 11}, {6, 2, 10}, {8, 6, 7},   {9, 8, 1}};
  for (int s = 0; s < subdiv; ++s) {
    std::map<std::pair<uint32_t, uint32_t>, uint32_t> mid;
    auto midpoint = [&](uint32_t a, uint32_t b) {
      const auto key = std::minmax(a, b);
      auto it = mid.find(key);
      if (it != mid.end()) return it->second;
      v.push_back(glm::normalize(v[a] + v[b]));
      return mid[key] = uint32_t(v.size() - 1);
    };
    std::vector<uvec3> next;
    for (const uvec3& tri : f) {
      const uint32_t a = midpoint(tri.x, tri.y);
      const uint32_t b = midpoint(tri.y, tri.z);
      const uint32_t c = midpoint(tri.z, tri.x);
      next.insert(next.end(), {{tri.x, a, c}, {tri.y, b, a}, {tri.z, c, b}, {a, b, c}});
    }
    f = std::move(next);
  }
  const auto base = static_cast<uint32_t>(positions.size());
  for (const vec3& p : v) positions.push_back(center + radius * p);
  for (const uvec3& tri : f) {
    triangles.push_back(tri + uvec3(base));
    mats.push_back(mat);
  }
}

MeanAndError mean_and_error(const std::vector<double>& values) {
  MeanAndError r;
  if (values.empty()) return r;
  double sum = 0.0;
  for (double v : values) sum += v;
  r.mean = sum / double(values.size());
  double ss = 0.0;
  for (double v : values) ss += (v - r.mean) * (v - r.mean);
  const double n = double(values.size());
  r.std_error = n > 1 ? std::sqrt(ss / (n - 1.0) / n) : 0.0;
  return r;
}

CommandResult run_command(const std::string& command) {
  const ScratchDir dir("pathview-test-cmd");
  const std::string out_path = (dir.path() / "out").string();
  const std::string err_path = (dir.path() / "err").string();
  const int raw = std::system((command + " >" + out_path + " 2>" + err_path + " </dev/null").c_str());
  CommandResult r;
  r.status = WIFEXITED(raw) ? WEXITSTATUS(raw) : -1;
  // Missing only when the shell never ran; the status (-1) says so.
  r.out = read_file(out_path).value_or("");
  r.err = read_file(err_path).value_or("");
  return r;
}

std::string slurp(const std::filesystem::path& path) {
  std::optional<std::string> bytes = read_file(path);
  if (!bytes) ADD_FAILURE() << "cannot read " << path.string();
  return bytes.value_or("");
}

std::string pathview_exe() { return PATHVIEW_EXE; }

std::vector<std::filesystem::path> files_with_extension(const std::string& folder, const std::string& extension) {
  std::vector<std::filesystem::path> files;
  for (const auto& e : std::filesystem::directory_iterator(folder))
    if (e.path().extension() == extension) files.push_back(e.path());
  std::sort(files.begin(), files.end());
  return files;
}

bool quick_tests() {
  const char* v = std::getenv("PATHVIEW_TEST_QUICK");
  return v && *v && std::string(v) != "0";
}

int samples(int n, int divisor) { return quick_tests() ? std::max(1, n / divisor) : n; }

}  // namespace pv::test
