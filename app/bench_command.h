// `pathview bench`: run time against error, throughput against Embree's limit,
// cost against scene size. The parts live in app/bench/; this file is the
// command line and the order things run in.
#pragma once

#include "cli_options.h"

#include <optional>
#include <string>

namespace pv {

struct BenchCommand {
  BenchCommand() {
    // The convergence runs default to a small image so that the reference and
    // every configuration fit in a few minutes; throughput has its own size.
    scene.settings.width = 128;
    scene.settings.height = 128;
  }
  SceneOptions scene;
  std::string out_dir;
  std::string reference;              // --reference REF.exr; empty: render and cache one
  std::string configs;                // --configs; empty: the default list
  std::string label;                  // --label; empty: the scene file's name
  std::optional<std::string> parts;   // --parts; unset: convergence,throughput,sizes (and baseline with --baseline)
  std::string baseline;               // --baseline EXE: another pathview build to run against this one
  bool quick = false;                 // --quick: a seconds-long smoke of every part
  // Unset: the default, or the --quick default.
  std::optional<double> seconds_per_config;
  std::optional<int> reference_spp;
  std::optional<double> target_relmse;
  std::optional<int> throughput_size;
  std::optional<int> rounds;
  std::optional<std::string> scene_sizes;
  std::optional<int> sizes_size;
};

void add_bench_command(CLI::App& app, BenchCommand& cmd);
int run_bench(const BenchCommand& cmd);

}  // namespace pv
