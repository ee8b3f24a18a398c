// Helpers shared by the tests: temporary folders, scene builders, statistics.
#pragma once

#include "file_util.h"
#include "render/renderer.h"
#include "scene/scene.h"

#include <filesystem>
#include <string>
#include <vector>

namespace pv::test {

// The app's ScratchDir named pathview-test-XXXXXX: a fresh folder under the
// system temp dir, removed with everything in it when this goes out of scope.
class TempDir : public ScratchDir {
 public:
  TempDir() : ScratchDir("pathview-test") {}
  ~TempDir();
  // Writes text to a file in the folder and returns its path.
  std::string write(const std::string& name, const std::string& text) const;
};

// The file's bytes (read_file). A file that cannot be read fails the calling
// test with its path and gives "".
std::string slurp(const std::filesystem::path& path);

// A closed, outward-facing triangulated sphere (an icosphere with `subdiv`
// subdivisions), appended to positions/triangles with material `mat`.
void append_icosphere(std::vector<vec3>& positions, std::vector<uvec3>& triangles, std::vector<uint32_t>& mats,
                      const vec3& center, float radius, int subdiv, uint32_t mat);

// An axis-aligned quad (two triangles) with normal (p1-p0)x(p2-p0) orientation
// given by the corner order p0, p1, p2, p3.
void append_quad(std::vector<vec3>& positions, std::vector<uvec3>& triangles, std::vector<uint32_t>& mats,
                 const vec3& p0, const vec3& p1, const vec3& p2, const vec3& p3, uint32_t mat);

// Writes a binary PPM (stb_image reads it) of w x h bytes, rows from the top.
void write_ppm(const std::string& path, int w, int h, const std::vector<glm::u8vec3>& px);

// Mean and standard error of the mean of a set of values.
struct MeanAndError {
  double mean = 0.0;
  double std_error = 0.0;
};
MeanAndError mean_and_error(const std::vector<double>& values);

// Runs a command, returns its exit status and captures stdout and stderr.
struct CommandResult {
  int status = -1;
  std::string out, err;
};
CommandResult run_command(const std::string& command);

// True under sanitizer builds (PATHVIEW_TEST_QUICK=1): statistical tests take
// fewer samples there; their tolerances follow the measured variance anyway.
bool quick_tests();
// n, or n / divisor (at least 1) when quick_tests().
int samples(int n, int divisor = 4);

// The built pathview executable.
std::string pathview_exe();

// The files in `folder` (not below) whose extension is `extension` (".obj"),
// sorted by name: the corpus tests' list of cases.
std::vector<std::filesystem::path> files_with_extension(const std::string& folder, const std::string& extension);

}  // namespace pv::test
