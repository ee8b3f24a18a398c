#include "render_command.h"

#include "film/error_estimate.h"
#include "film/film_io.h"
#include "film/image_io.h"
#include "load/open_scene.h"
#include "memory_check.h"
#include "partial_film.h"
#include "progress.h"
#include "render/renderer.h"
#include "render/stop_rule.h"
#include "report.h"

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <iostream>
#include <new>
#include <random>

#include <fcntl.h>
#include <unistd.h>

namespace pv {

namespace {
namespace fs = std::filesystem;
}  // namespace

// Why `path` cannot be written, or nothing: a known extension, a folder that
// exists, and a file created there (and removed again) prove it before the
// render starts. A probe file rather than access(): root passes access() on
// a read-only mount, and the atomic write creates a file in the same folder.
std::optional<std::string> output_problem(const std::string& path) {
  try {
    image_format_of(path);
  } catch (const ImageError& e) {
    return e.what();
  }
  const fs::path target(path);
  const fs::path dir = target.has_parent_path() ? target.parent_path() : fs::path(".");
  std::error_code ec;
  if (!fs::exists(dir, ec)) return path + ": folder '" + dir.string() + "' does not exist";
  if (!fs::is_directory(dir, ec)) return path + ": '" + dir.string() + "' is not a folder";
  if (fs::is_directory(target, ec)) return path + ": is a folder";
  std::random_device rd;
  const fs::path probe = dir / ("." + target.filename().string() + ".probe-" + std::to_string(getpid()) + "-" +
                                std::to_string(rd()));
  const int fd = ::open(probe.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0644);
  if (fd < 0) return path + ": cannot write in '" + dir.string() + "': " + std::strerror(errno);
  ::close(fd);
  ::unlink(probe.c_str());
  return std::nullopt;
}

namespace {

// Size of the scene file, for the memory estimate (0 when it cannot be read:
// the loader then says why).
uint64_t file_bytes(const std::string& path) {
  std::error_code ec;
  const auto size = fs::file_size(path, ec);
  return ec ? 0 : uint64_t(size);
}

int render(const RenderCommand& cmd, const char*& stage);

// The bar shows the goal nearest to done: samples, time or error.
void show_progress(ProgressBar& bar, const StopCriteria& stop, const RenderStats& st, double error) {
  const StopProgress p = stop_progress(stop, st.passes, st.seconds, error);
  char counts[96];
  switch (p.goal) {
    case StopReason::spp: bar.update(long(st.passes)); return;
    case StopReason::time:
      std::snprintf(counts, sizeof counts, "%s/%s, %llu spp", format_duration(st.seconds).c_str(),
                    format_duration(stop.seconds).c_str(), (unsigned long long)st.passes);
      break;
    case StopReason::target_error:
      if (error >= 0.0)
        std::snprintf(counts, sizeof counts, "%llu spp, error %.3g%% -> %.3g%%", (unsigned long long)st.passes,
                      100.0 * error, 100.0 * stop.target_error);
      else
        std::snprintf(counts, sizeof counts, "%llu spp, error ? -> %.3g%%", (unsigned long long)st.passes,
                      100.0 * stop.target_error);
      break;
  }
  bar.update(p.fraction, counts);
}

}  // namespace

void add_render_command(CLI::App& app, RenderCommand& cmd) {
  CLI::App* sub = app.add_subcommand("render", "Render a scene headless to image files");
  add_scene_options(*sub, cmd.scene, /*scene_required=*/true);
  sub->add_option("--out,-o", cmd.outputs,
                  "Output image; .exr and .pfm are linear HDR, .png is tonemapped sRGB. Repeat for several")
      ->required()
      ->type_name("FILE");
  sub->add_flag("--json", cmd.json, "Print the summary as one JSON object on stdout");
  sub->add_option_function<std::string>(
         "--shard",
         [&cmd](const std::string& text) {
           const ShardParse parsed = parse_shard(text);
           if (!parsed.shard) throw CLI::ValidationError("--shard", parsed.error);
           cmd.shard = *parsed.shard;
         },
         "Render only the samples i with i mod M = K (same seed on every shard); each .exr output is then a "
         "partial film for `pathview merge`, .png/.pfm show this shard's image")
      ->type_name("K/M");
  sub->add_option_function<std::string>(
         "--target-error",
         [&cmd](const std::string& text) {
           // A fraction (0.02) or a percentage (2%).
           const bool percent = !text.empty() && text.back() == '%';
           double v = 0.0;
           try {
             size_t used = 0;
             v = std::stod(text.substr(0, text.size() - (percent ? 1 : 0)), &used);
             if (used != text.size() - (percent ? 1 : 0)) throw std::invalid_argument(text);
           } catch (const std::exception&) {
             throw CLI::ValidationError("--target-error", "not a number: '" + text + "'");
           }
           if (percent) v /= 100.0;
           if (!(v > 0.0) || !std::isfinite(v)) throw CLI::ValidationError("--target-error", "must be above 0, got " + text);
           cmd.target_error = v;
         },
         "Stop after the first pass whose estimated relative error (sqrt of the mean per-pixel relMSE, as the "
         "summary prints it) is at or below E: a fraction (0.02) or a percentage (2%). --spp, if given, stays "
         "the upper bound")
      ->type_name("E");
  sub->add_option("--time", cmd.seconds,
                  "Stop after the pass that brings the render time to SECONDS or beyond; --spp, if given, stays the "
                  "upper bound")
      ->type_name("SECONDS")
      ->check(between(1e-3, 1e9));
  sub->final_callback([&cmd, sub] { cmd.spp_given = sub->count("--spp") > 0; });
}

int run_render(const RenderCommand& cmd) {
  // An allocation that fails past the memory check below is still reported
  // in words, naming what was being done.
  const char* stage = "checking the options";
  try {
    return render(cmd, stage);
  } catch (const std::bad_alloc&) {
    std::fprintf(stderr, "pathview render: out of memory while %s\n", stage);
    return 1;
  }
}

namespace {

int render(const RenderCommand& cmd, const char*& stage) {
  const SceneOptions& o = cmd.scene;
  if (auto err = validate(o.settings)) {
    std::fprintf(stderr, "pathview render: %s\n", err->c_str());
    return 2;
  }
  if (cmd.target_error > 0.0 && !cmd.shard.whole()) {
    std::fprintf(stderr, "pathview render: --target-error: a shard does not see the whole render's error; give --spp "
                         "(or --time) to each shard\n");
    return 2;
  }
  // With a stop rule and no --spp, only the rule ends the render.
  const bool stop_rule = cmd.target_error > 0.0 || cmd.seconds > 0.0;
  const int spp_bound = stop_rule && !cmd.spp_given ? kUnboundedSpp : o.settings.spp;
  const int passes = shard_passes(cmd.shard, spp_bound);
  if (passes == 0) {
    std::fprintf(stderr, "pathview render: --shard %u/%u: no sample index below --spp %d is %u mod %u (K must be below --spp)\n",
                 cmd.shard.index, cmd.shard.count, o.settings.spp, cmd.shard.index, cmd.shard.count);
    return 2;
  }
  // Every output must be writable before anything is rendered.
  for (const std::string& out : cmd.outputs) {
    if (const auto problem = output_problem(out)) {
      std::fprintf(stderr, "pathview render: %s\n", problem->c_str());
      return 2;
    }
  }
  const RenderMemory need = estimate_render_memory(o.settings.width, o.settings.height, /*sides=*/1,
                                                   /*with_outputs=*/true, file_bytes(o.scene_path));
  if (const auto refusal = check_render_memory(o.settings.width, o.settings.height, need)) {
    std::fprintf(stderr, "pathview render: %s\n", refusal->c_str());
    return 2;
  }

  stage = "loading the scene";
  OpenedScene opened;
  try {
    opened = open_scene(o);
  } catch (const SceneError& e) {
    std::fprintf(stderr, "pathview render: %s\n", e.what());
    return 2;
  }
  const std::shared_ptr<const PreparedScene>& prepared = opened.prepared;
  const CameraSpec& camera = opened.camera;
  std::vector<std::string> warnings = prepared->scene.warnings;
  if (opened.environment_notice) std::fprintf(stderr, "note: %s\n", opened.environment_notice->c_str());
  if (opened.light_sampling != o.settings.light_sampling) {
    if (opened.light_sampling == LightSampling::mis)
      std::fprintf(stderr, "note: bdpt starts light subpaths on emitters only: with this environment light it renders as mis\n");
    else
      warnings.push_back("scene has no emitters: light sampling is skipped");
  }
  if (opened.light_sampling == LightSampling::bdpt && o.settings.path_loop == PathLoop::batch)
    std::fprintf(stderr, "note: bdpt renders through the scalar path loop\n");
  for (const std::string& w : warnings) std::fprintf(stderr, "warning: %s\n", w.c_str());

  stage = "allocating the film";
  std::unique_ptr<Renderer> made;
  try {
    RenderSettings settings = o.settings;
    settings.spp = spp_bound;
    made = std::make_unique<Renderer>(prepared, settings, camera);
  } catch (const EnvironmentError& e) {
    std::fprintf(stderr, "pathview render: %s\n", e.what());
    return 2;
  }
  Renderer& renderer = *made;
  renderer.set_shard(cmd.shard);
  renderer.set_path_length_stats(cmd.json);  // the JSON's energy-by-length table
  if (const EnvironmentImage* map = renderer.environment() ? renderer.environment()->image() : nullptr; map && map->replaced) {
    warnings.push_back("env map '" + map->path + "': " + std::to_string(map->replaced) +
                       " NaN, infinite or negative values set to 0");
    std::fprintf(stderr, "warning: %s\n", warnings.back().c_str());
  }
  stage = "rendering";
  const StopCriteria stop{uint64_t(passes), cmd.target_error, cmd.seconds};
  ProgressBar progress("render", passes);
  std::optional<StopReason> stopped_by;
  while (!stopped_by) {
    renderer.render_pass();
    const RenderStats& st = renderer.stats();
    // The estimate only where a rule reads it: it is a pass over the film.
    const double error = stop.needs_error() ? estimate_error(renderer.film()).relative_error : -1.0;
    stopped_by = stop_reason(stop, st.passes, st.seconds, error);
    show_progress(progress, stop, st, error);
  }
  progress.finish();

  stage = "writing the images";
  const Film& film = renderer.film();
  Image image{film.width(), film.height(), film.mean_image()};
  RenderReport report = make_report(renderer, o.scene_path, cmd.outputs, warnings);
  if (stop_rule) report.stop = stop;
  report.stopped_by = stopped_by;
  // A shard's .exr outputs are partial films: what the merge reads back.
  std::string metadata;
  if (!cmd.shard.whole()) {
    try {
      metadata = partial_film_metadata(report, scene_content_hash(o.scene_path, prepared->scene, o.settings), cmd.shard).dump();
    } catch (const SceneError& e) {
      std::fprintf(stderr, "pathview render: %s\n", e.what());
      return 1;
    }
  }
  int status = 0;
  for (const std::string& out : cmd.outputs) {
    try {
      if (!metadata.empty() && image_format_of(out) == ImageFormat::exr) write_partial_film(out, film, metadata);
      else write_image(out, image);
    } catch (const ImageError& e) {
      std::fprintf(stderr, "pathview render: %s\n", e.what());
      status = 1;
    }
  }

  if (cmd.json) {
    nlohmann::json j = to_json(report);
    if (stop_rule && !cmd.spp_given) j["stop"]["max_spp"] = nullptr;  // no bound but the rule
    if (!cmd.shard.whole()) j["shard"] = {{"index", cmd.shard.index}, {"count", cmd.shard.count}};
    std::cout << j.dump(2) << std::endl;
  }
  else std::fprintf(stderr, "%s\n", summary_line(report).c_str());
  return status;
}

}  // namespace

}  // namespace pv
