// `pathview merge`: the partial films of one render's shards -> checked to
// belong together -> summed in shard order -> image files + the summary line
// `render` prints.
#pragma once

#include <CLI/CLI.hpp>

#include <string>
#include <vector>

namespace pv {

struct MergeCommand {
  std::vector<std::string> parts;
  std::vector<std::string> outputs;
  bool allow_missing = false;
  bool json = false;
};

void add_merge_command(CLI::App& app, MergeCommand& cmd);
// 0: merged; 2: bad parts or outputs (nothing written); 1: an output failed.
int run_merge(const MergeCommand& cmd);

}  // namespace pv
