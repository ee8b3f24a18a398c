#include "bench_command.h"

#include "bench/baseline.h"
#include "bench/bench_report.h"
#include "bench/configs.h"
#include "bench/convergence.h"
#include "bench/reference.h"
#include "bench/scene_sizes.h"
#include "bench/throughput.h"
#include "load/open_scene.h"

#include <tbb/info.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <new>
#include <sstream>
#include <stdexcept>

namespace pv {
namespace {

namespace fs = std::filesystem;

// An option that fills a std::optional.
template <typename T>
CLI::Option* add_optional(CLI::App& cmd, const std::string& name, std::optional<T>& target, const std::string& help) {
  return cmd.add_option_function<T>(name, [&target](const T& v) { target = v; }, help);
}

// What one run does, with --quick and the defaults resolved.
struct BenchPlan {
  bool convergence = false, throughput = false, sizes = false, baseline = false;
  std::string parts;
  double seconds_per_config = 8.0;
  int reference_spp = 4096;
  int throughput_size = 512;
  int rounds = 5;
  std::string scene_sizes = "1e3,1e4,1e5,1e6,1e7";
  int sizes_size = 256;
};

std::optional<BenchPlan> make_plan(const BenchCommand& cmd, std::string& error) {
  BenchPlan p;
  if (cmd.quick) {
    p.seconds_per_config = 0.2;
    p.reference_spp = 16;
    p.throughput_size = 32;
    p.rounds = 1;
    p.scene_sizes = "1e3";
    p.sizes_size = 32;
  }
  p.seconds_per_config = cmd.seconds_per_config.value_or(p.seconds_per_config);
  p.reference_spp = cmd.reference_spp.value_or(p.reference_spp);
  p.throughput_size = cmd.throughput_size.value_or(p.throughput_size);
  p.rounds = cmd.rounds.value_or(p.rounds);
  p.scene_sizes = cmd.scene_sizes.value_or(p.scene_sizes);
  p.sizes_size = cmd.sizes_size.value_or(p.sizes_size);

  const std::string default_parts = "convergence,throughput,sizes";
  p.parts = cmd.parts.value_or(cmd.baseline.empty() ? default_parts : default_parts + ",baseline");
  std::istringstream in(p.parts);
  std::string part;
  while (std::getline(in, part, ',')) {
    if (part == "convergence") p.convergence = true;
    else if (part == "throughput") p.throughput = true;
    else if (part == "sizes") p.sizes = true;
    else if (part == "baseline") p.baseline = true;
    else if (!part.empty()) {
      error = "unknown part '" + part + "' in --parts (known: convergence,throughput,sizes,baseline)";
      return std::nullopt;
    }
  }
  if (!p.convergence && !p.throughput && !p.sizes && !p.baseline) {
    error = "--parts names no part";
    return std::nullopt;
  }
  if (p.baseline && cmd.baseline.empty()) {
    error = "--parts baseline needs --baseline EXE (the pathview build to compare this one with)";
    return std::nullopt;
  }
  return p;
}

// The output folder exists (or is created) and accepts files.
std::optional<std::string> check_out_dir(const std::string& dir) {
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) return dir + ": cannot create output folder: " + ec.message();
  if (!fs::is_directory(dir)) return dir + ": not a folder";
  const fs::path probe = fs::path(dir) / ".pathview-bench-probe";
  std::ofstream f(probe);
  if (!f) return dir + ": output folder is not writable";
  f.close();
  fs::remove(probe, ec);
  return std::nullopt;
}

// The same settings at another width, keeping the aspect ratio.
RenderSettings at_width(RenderSettings s, int width) {
  s.height = std::max(1, int(std::lround(double(width) * s.height / s.width)));
  s.width = width;
  return s;
}

std::string machine_description() {
  std::string cpu = "unknown CPU";
  std::ifstream info("/proc/cpuinfo");
  for (std::string line; std::getline(info, line);) {
    if (line.rfind("model name", 0) == 0) {
      cpu = line.substr(line.find(':') + 2);
      break;
    }
  }
  std::string load = "?";
  if (std::ifstream l("/proc/loadavg"); l) l >> load;
  return cpu + ", " + std::to_string(tbb::info::default_concurrency()) + " hardware threads, 1-minute load average " +
         load + " at the start";
}

std::string command_line(const BenchCommand& cmd, const BenchPlan& p) {
  const RenderSettings& s = cmd.scene.settings;
  std::ostringstream o;
  o << "pathview bench " << cmd.scene.scene_path << " --out " << cmd.out_dir << " --parts " << p.parts;
  if (cmd.quick) o << " --quick";
  if (!cmd.baseline.empty()) o << " --baseline " << cmd.baseline;
  if (p.convergence || p.baseline) {
    o << " --width " << s.width << " --height " << s.height << " --time " << p.seconds_per_config;
    if (!cmd.configs.empty()) o << " --configs " << cmd.configs;
    if (!cmd.label.empty()) o << " --label '" << cmd.label << "'";
    if (!cmd.reference.empty()) o << " --reference " << cmd.reference;
    else o << " --reference-spp " << p.reference_spp;
    if (cmd.target_relmse) o << " --target-relmse " << *cmd.target_relmse;
  }
  if (p.throughput || p.sizes || p.baseline) o << " --rounds " << p.rounds;
  if (p.throughput || p.baseline) o << " --throughput-size " << p.throughput_size;
  if (p.sizes) o << " --scene-sizes " << p.scene_sizes << " --sizes-size " << p.sizes_size;
  o << " --light-sampling " << to_string(s.light_sampling) << " --rr " << s.rr_alpha << " --max-bounces " << s.max_bounces
    << " --seed " << s.seed;
  if (s.sampler != RenderSettings{}.sampler) o << " --sampler " << to_string(s.sampler);
  if (s.path_loop != RenderSettings{}.path_loop) o << " --path-loop " << to_string(s.path_loop);
  if (s.threads > 0) o << " --threads " << s.threads;
  return o.str();
}

int fail(const std::string& message) {
  std::fprintf(stderr, "pathview bench: %s\n", message.c_str());
  return 2;
}

// Runs one part of the bench. A part that throws is recorded and reported
// on stderr at once, and the parts after it still run: one failure does not
// cost the others' measurements, and summary.md shows what did run.
template <typename Part>
void run_part(const char* name, bench::BenchResults& results, Part&& part) {
  auto record = [&](const std::string& message, int status) {
    std::fprintf(stderr, "pathview bench: %s failed: %s\n", name, message.c_str());
    results.failures.push_back({name, message, status});
  };
  try {
    part();
  } catch (const bench::BuildRunError& e) {
    record(e.what(), e.status);
  } catch (const SceneError& e) {
    record(e.what(), 2);
  } catch (const ImageError& e) {
    record(e.what(), 2);
  } catch (const std::bad_alloc&) {
    record("out of memory", 1);
  } catch (const std::exception& e) {
    record(e.what(), 1);
  }
}

// The parts measured against the reference cannot run without it.
void require_reference(const bench::BenchResults& results) {
  if (!results.reference) throw std::runtime_error("not run: it needs the reference, which failed");
}

}  // namespace

void add_bench_command(CLI::App& app, BenchCommand& cmd) {
  CLI::App* sub = app.add_subcommand(
      "bench",
      "Benchmark: run time against error per configuration (convergence.csv, convergence.png, summary.md), "
      "throughput against Embree's limit, thread scaling, cost against scene size");
  add_scene_options(*sub, cmd.scene, /*scene_required=*/true);
  sub->add_option("--out", cmd.out_dir, "Output folder for CSV, plot and summary")->required()->type_name("DIR");
  sub->add_option("--reference", cmd.reference,
                  "Reference image (.exr/.pfm) at --width x --height; default: render one and cache it in DIR")
      ->type_name("REF.exr");
  add_optional(*sub, "--reference-spp", cmd.reference_spp, "Samples per pixel of the rendered reference [4096]")
      ->check(at_least(1));
  add_optional(*sub, "--time", cmd.seconds_per_config, "Render time per configuration in seconds [8]")
      ->check(between(0.001, 1e6))
      ->type_name("SECONDS");
  sub->add_option("--configs", cmd.configs,
                  "Comma-separated configurations, each " + bench::config_help() +
                      ". Names with identical settings run once, each run takes --time [default = " +
                      bench::default_config_list() + "]")
      ->type_name("LIST");
  sub->add_option("--label", cmd.label, "Scene name in summary.md's titles and tables [the scene file's name]")
      ->type_name("NAME");
  add_optional(*sub, "--target-relmse", cmd.target_relmse,
               "relMSE for 'time to target' [the brute-force run's final relMSE]")
      ->check(at_least(1));
  add_optional(*sub, "--parts", cmd.parts,
               "Which parts run: convergence,throughput,sizes,baseline [convergence,throughput,sizes; with "
               "--baseline also baseline]")
      ->type_name("LIST");
  sub->add_option("--baseline", cmd.baseline,
                  "Another pathview build (e.g. the one before a change) to run against this one, both as child "
                  "processes in --rounds interleaved rounds: paths/s, rays/s, integrator/Embree, one-thread paths/s "
                  "(bench --parts throughput) and efficiency 1/(relMSE x s) of the same --width x --height render "
                  "taking about --time; baseline.csv and a summary table of both builds' medians and ratios")
      ->type_name("EXE");
  add_optional(*sub, "--throughput-size", cmd.throughput_size, "Image width of the throughput runs [512]")
      ->check(between(1, 16384))
      ->type_name("W");
  add_optional(*sub, "--rounds", cmd.rounds, "Interleaved rounds of the throughput, size and baseline runs (medians) [5]")
      ->check(at_least(1));
  add_optional(*sub, "--scene-sizes", cmd.scene_sizes, "Triangle counts of the generated scenes [1e3,1e4,1e5,1e6,1e7]")
      ->type_name("LIST");
  add_optional(*sub, "--sizes-size", cmd.sizes_size, "Image width of the scene-size runs [256]")
      ->check(between(1, 16384))
      ->type_name("W");
  sub->add_flag("--quick", cmd.quick, "A seconds-long smoke run of every part (what CTest runs)");
}

int run_bench(const BenchCommand& cmd) {
  const SceneOptions& o = cmd.scene;
  if (auto err = validate(o.settings)) return fail(*err);
  std::string error;
  const auto plan = make_plan(cmd, error);
  if (!plan) return fail(error);
  const std::string config_list = cmd.configs.empty() ? bench::default_config_list() : cmd.configs;
  // Checked before the scene loads; resolved again once it is known whether it has emitters.
  if (!bench::resolve_configs(config_list, o.settings, error)) return fail(error);
  const std::vector<uint64_t> sizes = bench::parse_sizes(plan->scene_sizes);
  if (plan->sizes && sizes.empty()) return fail("--scene-sizes: expected triangle counts like 1e3,1e4, got '" + plan->scene_sizes + "'");
  if (auto err = check_out_dir(cmd.out_dir)) return fail(*err);
  if (plan->baseline) {
    if (auto err = bench::baseline_problem(cmd.baseline)) return fail(*err);
  } else if (!cmd.baseline.empty()) {
    std::fprintf(stderr, "warning: --baseline is not used: --parts has no baseline\n");
  }

  OpenedScene opened;
  try {
    opened = open_scene(o);
  } catch (const SceneError& e) {
    return fail(e.what());
  }
  const std::shared_ptr<const PreparedScene>& prepared = opened.prepared;
  const CameraSpec& camera = opened.camera;
  for (const std::string& w : prepared->scene.warnings) std::fprintf(stderr, "warning: %s\n", w.c_str());
  const bool has_lights = opened.has_lights;
  const auto configs = bench::resolve_configs(config_list, o.settings, error, has_lights);
  if (!configs) return fail(error);
  bench::BaselineRequest breq{cmd.baseline, o.scene_path, o.settings, camera, o.embree, plan->throughput_size,
                              plan->rounds, plan->seconds_per_config};
  if (plan->baseline) {
    // An option the baseline lacks stops the run here, not after the other parts.
    try {
      bench::probe_baseline(breq);
    } catch (const bench::BuildRunError& e) {
      std::fprintf(stderr, "pathview bench: %s\n", e.what());
      return e.status;
    }
  }

  bench::BenchResults results;
  results.scene_path = o.scene_path;
  results.label = cmd.label.empty() ? fs::path(o.scene_path).stem().string() : cmd.label;
  results.scene_has_lights = has_lights;
  results.command_line = command_line(cmd, *plan);
  results.machine = machine_description();
  results.base = o.settings;
  results.camera = camera;
  results.target_relmse = cmd.target_relmse;
  const fs::path out(cmd.out_dir);

  // The reference the convergence runs and the builds' renders are measured
  // against. A file given with --reference is the user's input, checked
  // before any part runs (as the baseline is); a rendered one is a part.
  if (plan->convergence || plan->baseline) {
    const bench::ReferenceRequest req{cmd.reference, cmd.out_dir, o.scene_path, bench::reference_settings(o.settings),
                                      camera, plan->reference_spp};
    if (!cmd.reference.empty()) {
      try {
        results.reference = bench::get_reference(req, prepared);
      } catch (const ImageError& e) {
        return fail(e.what());
      }
    } else {
      run_part("reference", results, [&] { results.reference = bench::get_reference(req, prepared); });
    }
  }
  // Run time against error.
  if (plan->convergence) {
    run_part("convergence", results, [&] {
      require_reference(results);
      std::fprintf(stderr, "convergence: %zu runs x %g s\n", configs->size(), plan->seconds_per_config);
      const bench::ConvergenceRequest creq{*configs, camera, plan->seconds_per_config, &results.reference->image};
      results.convergence = bench::run_convergence(creq, prepared);
      const std::string csv = (out / "convergence.csv").string();
      bench::write_convergence_csv(csv, results.convergence);
      results.plot_note = bench::plot_convergence(csv, (out / "convergence.png").string());
    });
  }
  // Throughput against its limit, and thread scaling.
  if (plan->throughput) {
    run_part("throughput", results, [&] {
      const bench::ThroughputRequest treq{at_width(o.settings, plan->throughput_size), camera, plan->rounds};
      results.throughput = bench::measure_throughput(treq, prepared);
      bench::write_throughput_csv((out / "throughput.csv").string(), *results.throughput);
    });
  }
  // Cost against scene size.
  if (plan->sizes) {
    run_part("sizes", results, [&] {
      const bench::SceneSizeRequest sreq{sizes, at_width(o.settings, plan->sizes_size), camera, plan->rounds};
      results.scene_sizes = bench::measure_scene_sizes(sreq, prepared->scene);
      bench::write_scene_sizes_csv((out / "scene_sizes.csv").string(), results.scene_sizes);
    });
  }
  // This build against the baseline build.
  if (plan->baseline) {
    run_part("baseline", results, [&] {
      require_reference(results);
      breq.reference = &results.reference->image;
      results.baseline = bench::compare_with_baseline(breq);
      bench::write_baseline_csv((out / "baseline.csv").string(), *results.baseline);
    });
  }
  // The summary of the parts that ran, whichever failed.
  const size_t failed_parts = results.failures.size();
  run_part("summary", results, [&] { bench::write_summary((out / "summary.md").string(), results); });
  const bool summary_written = results.failures.size() == failed_parts;
  if (summary_written) {
    std::ifstream summary(out / "summary.md");
    std::cout << summary.rdbuf();
    std::fprintf(stderr, "wrote %s\n", (out / "summary.md").c_str());
  }
  if (!results.failures.empty()) {
    std::string parts;
    for (const bench::PartFailure& f : results.failures) parts += (parts.empty() ? "" : ", ") + f.part;
    std::fprintf(stderr, "pathview bench: failed: %s%s\n", parts.c_str(),
                 summary_written ? " (summary.md holds the parts that ran)" : "");
    return results.failures.front().status;
  }
  return 0;
}

}  // namespace pv
