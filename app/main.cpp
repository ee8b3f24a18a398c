// pathview: one executable, four subcommands (view is the default:
// `pathview SCENE [options]` is `pathview view SCENE [options]`).
#include "bench_command.h"
#include "merge_command.h"
#include "render_command.h"
#include "view_command.h"

#include "base/lane_isa.h"

#include <CLI/CLI.hpp>

#include <cstdio>
#include <exception>
#include <new>
#include <string>
#include <vector>

int main(int argc, char** argv) {
  // PATHVIEW_ISA read before any work: a bad value ends the program here.
  (void)pv::best_lane_isa();
  CLI::App app{
      "pathview: an interactive progressive path tracer.\n"
      "Without a subcommand, `pathview [SCENE] [options]` is `pathview view [SCENE] [options]` (the bundled Cornell "
      "box if no scene)."};
  app.set_help_all_flag("--help-all", "Show help for every subcommand");
  app.require_subcommand(0, 1);

  pv::RenderCommand render;
  pv::ViewCommand view;
  pv::BenchCommand bench;
  pv::MergeCommand merge;
  pv::add_render_command(app, render);
  pv::add_view_command(app, view);
  pv::add_bench_command(app, bench);
  pv::add_merge_command(app, merge);

  pv::CommandWords words = pv::with_default_subcommand(app, std::vector<std::string>(argv + 1, argv + argc));
  if (!words.error.empty()) {
    std::fprintf(stderr, "pathview: %s\nRun `pathview --help` for usage.\n", words.error.c_str());
    return 2;
  }
  std::vector<char*> args{argv[0]};
  for (std::string& w : words.args) args.push_back(w.data());
  try {
    app.parse(int(args.size()), args.data());
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    std::fprintf(stderr, "pathview: %s\nRun `pathview --help` for usage.\n", e.what());
    return 2;
  }

  try {
    if (app.got_subcommand("render")) return pv::run_render(render);
    if (app.got_subcommand("bench")) return pv::run_bench(bench);
    if (app.got_subcommand("merge")) return pv::run_merge(merge);
    if (view.scene.scene_path.empty()) view.scene.scene_path = pv::default_scene_path();
    return pv::run_view(view);
  } catch (const std::bad_alloc&) {
    // `render` names the step itself; this covers the others.
    std::fprintf(stderr, "pathview: error: out of memory\n");
    return 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "pathview: error: %s\n", e.what());
    return 1;
  }
}
