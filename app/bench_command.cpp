#include "bench_command.h"

#include <cstdio>

namespace pv {

void add_bench_command(CLI::App& app, BenchCommand& cmd) {
  CLI::App* sub = app.add_subcommand("bench", "Benchmark: run time against error, throughput, scaling");
  add_scene_options(*sub, cmd.scene, /*scene_required=*/true);
  sub->add_option("--out", cmd.out_dir, "Output folder for CSV, plot and summary")->required()->type_name("DIR");
}

int run_bench(const BenchCommand& cmd) {
  std::fprintf(stderr, "pathview bench: not implemented yet\n");
  return 2;
}

}  // namespace pv
