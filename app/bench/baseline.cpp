#include "baseline.h"

#include "cli_options.h"
#include "convergence.h"
#include "file_util.h"
#include "progress.h"

#include <nlohmann/json.hpp>

#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <map>
#include <sstream>

extern char** environ;

namespace pv::bench {
namespace {

namespace fs = std::filesystem;

// A scratch folder for the builds' output; failing to make one is this
// build's failure (status 1).
ScratchDir make_scratch_dir() {
  try {
    return ScratchDir("pathview-baseline");
  } catch (const ScratchDirError& e) {
    throw BuildRunError(e.what(), 1);
  }
}

struct ChildResult {
  int status = -1;  // the exit status; -1: it did not start or was killed
  std::string out, err;
};

// Runs exe with these arguments as a child process: no shell (a path with
// spaces is one argument), stdin from /dev/null, stdout and stderr into
// files in `dir` named after `tag`, read back once it has exited.
ChildResult run_child(const std::string& exe, const std::vector<std::string>& args, const fs::path& dir,
                      const std::string& tag) {
  std::vector<std::string> words{exe};
  words.insert(words.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (std::string& w : words) argv.push_back(w.data());
  argv.push_back(nullptr);
  const std::string out_path = (dir / (tag + ".out")).string(), err_path = (dir / (tag + ".err")).string();

  posix_spawn_file_actions_t files;
  posix_spawn_file_actions_init(&files);
  posix_spawn_file_actions_addopen(&files, STDIN_FILENO, "/dev/null", O_RDONLY, 0);
  posix_spawn_file_actions_addopen(&files, STDOUT_FILENO, out_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_addopen(&files, STDERR_FILENO, err_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  pid_t pid = 0;
  const int spawned = posix_spawn(&pid, exe.c_str(), &files, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&files);
  ChildResult r;
  if (spawned != 0) {
    r.err = std::string("cannot start it: ") + std::strerror(spawned);
    return r;
  }
  int wstatus = 0;
  while (waitpid(pid, &wstatus, 0) < 0) {
    if (errno == EINTR) continue;
    r.err = std::string("cannot wait for it: ") + std::strerror(errno);
    return r;
  }
  r.out = read_file(out_path).value_or("");
  r.err = read_file(err_path).value_or("");
  if (WIFEXITED(wstatus)) r.status = WEXITSTATUS(wstatus);
  else if (WIFSIGNALED(wstatus)) r.err += "\nkilled by signal " + std::to_string(WTERMSIG(wstatus)) + " (" + strsignal(WTERMSIG(wstatus)) + ")";
  return r;
}

// The line of a child's stderr that says what went wrong: the last one with
// text, skipping CLI11's "Run ... --help" hint after a parse error.
std::string error_line(const std::string& err) {
  std::string found;
  std::istringstream lines(err);
  for (std::string line; std::getline(lines, line);) {
    line = line.substr(line.rfind('\r') == std::string::npos ? 0 : line.rfind('\r') + 1);  // a redrawn progress line
    const size_t first = line.find_first_not_of(" \t");
    if (first == std::string::npos || line.compare(first, 4, "Run ") == 0) continue;
    found = line.substr(first);
  }
  return found.empty() ? "(nothing on stderr)" : found;
}

// One of the two builds, and the bench's exit status when it fails.
struct Build {
  std::string name;  // "this build", "the baseline"
  std::string exe;
  std::string tag;   // its files' names in the scratch folder
  int failure_status = 1;
};

std::string this_exe() {
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  return ec ? std::string("/proc/self/exe") : exe.string();
}

// Runs a build; its failure (a non-zero exit) is a BuildRunError quoting it.
ChildResult run_build(const Build& b, const std::vector<std::string>& args, const fs::path& dir) {
  ChildResult r = run_child(b.exe, args, dir, b.tag);
  if (r.status != 0) {
    const std::string how = r.status < 0 ? std::string("failed") : "exited with status " + std::to_string(r.status);
    throw BuildRunError(b.name + " " + b.exe + ": `" + args.front() + "` " + how + ": " + error_line(r.err), b.failure_status);
  }
  return r;
}

void append(std::vector<std::string>& to, const std::vector<std::string>& more) { to.insert(to.end(), more.begin(), more.end()); }

// `render SCENE <options> --width W --height H --spp N --out IMAGE --json`, the seed given.
std::vector<std::string> render_arguments(const BaselineRequest& req, int width, int height, int spp, uint64_t seed,
                                          const fs::path& image) {
  RenderSettings s = req.settings;
  s.seed = seed;
  std::vector<std::string> a{"render", req.scene_path};
  append(a, scene_arguments(s, req.camera, req.embree));
  append(a, {"--width", std::to_string(width), "--height", std::to_string(height), "--spp", std::to_string(spp),
             "--out", image.string(), "--json"});
  return a;
}

// `bench SCENE <options> --parts throughput --rounds 1 --throughput-size W --out DIR`.
std::vector<std::string> throughput_arguments(const BaselineRequest& req, const fs::path& out) {
  std::vector<std::string> a{"bench", req.scene_path};
  append(a, scene_arguments(req.settings, req.camera, req.embree));
  append(a, {"--width", std::to_string(req.settings.width), "--height", std::to_string(req.settings.height), "--parts",
             "throughput", "--rounds", "1", "--throughput-size", std::to_string(req.throughput_width), "--out",
             out.string()});
  return a;
}

std::vector<std::string> split(const std::string& line, char by) {
  std::vector<std::string> cells;
  std::istringstream in(line);
  for (std::string cell; std::getline(in, cell, by);) cells.push_back(cell);
  return cells;
}

// The last row of a CSV file, by its header's names: an older build's file
// has fewer columns.
std::map<std::string, double> last_row(const fs::path& csv, const Build& b) {
  std::istringstream lines(read_file(csv).value_or(""));  // unreadable: the no-row error below
  std::string header, row;
  std::getline(lines, header);
  for (std::string line; std::getline(lines, line);)
    if (!line.empty()) row = line;
  const std::vector<std::string> names = split(header, ','), values = split(row, ',');
  if (names.empty() || values.size() != names.size())
    throw BuildRunError(b.name + " " + b.exe + ": " + csv.string() + " has no row matching its header", b.failure_status);
  std::map<std::string, double> cells;
  for (size_t i = 0; i < names.size(); ++i) cells[names[i]] = std::strtod(values[i].c_str(), nullptr);
  return cells;
}

double column(const std::map<std::string, double>& row, const std::string& name, const Build& b) {
  const auto it = row.find(name);
  if (it == row.end())
    throw BuildRunError(b.name + " " + b.exe + ": its throughput.csv has no column " + name, b.failure_status);
  return it->second;
}

struct Measured {
  double paths_per_second = 0.0, rays_per_second = 0.0, ratio_to_embree = 0.0, one_thread_paths_per_second = 0.0;
  int width = 0, height = 0;
};

Measured measure_throughput_of(const BaselineRequest& req, const Build& b, const fs::path& dir) {
  const fs::path out = dir / (b.tag + "-bench");
  run_build(b, throughput_arguments(req, out), dir);
  const auto row = last_row(out / "throughput.csv", b);
  return {column(row, "paths_per_second", b),
          column(row, "rays_per_second", b),
          column(row, "ratio_to_embree", b),
          column(row, "one_thread_paths_per_second", b),
          int(column(row, "width", b)),
          int(column(row, "height", b))};
}

struct Rendered {
  double seconds = 0.0;
  Image image;
};

Rendered render_with(const BaselineRequest& req, const Build& b, int width, int height, int spp, uint64_t seed,
                     const fs::path& dir) {
  const fs::path image = dir / (b.tag + ".pfm");
  const ChildResult r = run_build(b, render_arguments(req, width, height, spp, seed, image), dir);
  const nlohmann::json j = nlohmann::json::parse(r.out, nullptr, /*allow_exceptions=*/false);
  if (!j.is_object() || !j.contains("seconds") || !j["seconds"].is_number())
    throw BuildRunError(b.name + " " + b.exe + ": `render --json` printed no JSON object with \"seconds\"", b.failure_status);
  try {
    return {j["seconds"].get<double>(), read_pfm(image.string())};
  } catch (const ImageError& e) {
    throw BuildRunError(b.name + " " + b.exe + ": " + e.what(), b.failure_status);
  }
}

// The spp at which one render of this build takes about the time asked: a
// one-sample render, then (if that was quick) one of about a tenth of the
// time, whose rate no longer carries the first pass's start-up.
int choose_spp(const BaselineRequest& req, const Build& self, const fs::path& dir) {
  const int w = req.settings.width, h = req.settings.height;
  constexpr int kMaxSpp = 1 << 24;
  double spp = 1.0, seconds = render_with(req, self, w, h, 1, req.settings.seed, dir).seconds;
  const double tenth = 0.1 * req.seconds_per_render;
  if (seconds < tenth) {
    spp = std::clamp(std::ceil(tenth / std::max(seconds, 1e-6)), 2.0, double(kMaxSpp));
    seconds = render_with(req, self, w, h, int(spp), req.settings.seed, dir).seconds;
  }
  return int(std::clamp(std::round(req.seconds_per_render * spp / std::max(seconds, 1e-9)), 1.0, double(kMaxSpp)));
}

}  // namespace

std::optional<std::string> baseline_problem(const std::string& exe) {
  std::error_code ec;
  const std::string name = "--baseline " + exe;
  if (!fs::exists(exe, ec)) return name + ": no such file";
  if (fs::is_directory(exe, ec)) return name + ": is a folder, not an executable";
  if (::access(exe.c_str(), X_OK) != 0) return name + ": not executable";
  const ScratchDir dir = make_scratch_dir();
  const ChildResult help = run_child(exe, {"bench", "--help"}, dir.path(), "help");
  if (help.status != 0)
    return name + ": `" + exe + " bench --help` " +
           (help.status < 0 ? std::string("failed") : "exited with status " + std::to_string(help.status)) + ": " +
           error_line(help.err);
  return std::nullopt;
}

void probe_baseline(const BaselineRequest& req) {
  const ScratchDir dir = make_scratch_dir();
  render_with(req, {"the baseline", req.baseline_exe, "baseline", 2}, 8, 8, 1, req.settings.seed, dir.path());
}

BaselineResult compare_with_baseline(const BaselineRequest& req) {
  const Build self{"this build", this_exe(), "this", 1}, base{"the baseline", req.baseline_exe, "baseline", 2};
  const ScratchDir dir = make_scratch_dir();
  BaselineResult result;
  result.baseline_exe = base.exe;
  result.this_exe = self.exe;
  result.width = req.settings.width;
  result.height = req.settings.height;

  std::fprintf(stderr, "baseline: %d round%s of this build against %s\n", req.rounds, req.rounds == 1 ? "" : "s",
               base.exe.c_str());
  result.spp = choose_spp(req, self, dir.path());
  ProgressBar progress("baseline", req.rounds, "rounds");
  for (int round = 0; round < req.rounds; ++round) {
    BaselineRound r;
    r.seed = req.settings.seed + uint64_t(round);
    r.baseline_first = round % 2 == 0;
    const std::pair<const Build*, BuildMeasures*> order[2] = {
        r.baseline_first ? std::pair{&base, &r.baseline} : std::pair{&self, &r.self},
        r.baseline_first ? std::pair{&self, &r.self} : std::pair{&base, &r.baseline}};
    // Throughput, then the same image from both.
    for (const auto& [build, m] : order) {
      const Measured t = measure_throughput_of(req, *build, dir.path());
      m->paths_per_second = t.paths_per_second;
      m->rays_per_second = t.rays_per_second;
      m->ratio_to_embree = t.ratio_to_embree;
      m->one_thread_paths_per_second = t.one_thread_paths_per_second;
      result.throughput_width = t.width;
      result.throughput_height = t.height;
    }
    for (const auto& [build, m] : order) {
      const Rendered img = render_with(req, *build, result.width, result.height, result.spp, r.seed, dir.path());
      if (img.image.width != result.width || img.image.height != result.height)
        throw BuildRunError(build->name + " " + build->exe + ": rendered " + std::to_string(img.image.width) + "x" +
                                std::to_string(img.image.height) + ", asked for " + std::to_string(result.width) +
                                "x" + std::to_string(result.height),
                            build->failure_status);
      m->seconds = img.seconds;
      m->relmse = image_errors(img.image.pixels, req.reference->pixels).relmse;
      m->efficiency = efficiency(m->relmse, m->seconds);
    }
    result.rounds.push_back(r);
    progress.update(round + 1);
  }
  progress.finish();
  return result;
}

}  // namespace pv::bench
