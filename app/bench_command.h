// `pathview bench`: run time against error, throughput against Embree's limit,
// cost against scene size.
#pragma once

#include "cli_options.h"

namespace pv {

struct BenchCommand {
  SceneOptions scene;
  std::string out_dir;
};

void add_bench_command(CLI::App& app, BenchCommand& cmd);
int run_bench(const BenchCommand& cmd);

}  // namespace pv
