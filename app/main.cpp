// pathview: one executable, four subcommands (view is the default).
#include "bench_command.h"
#include "merge_command.h"
#include "render_command.h"
#include "view_command.h"

#include <CLI/CLI.hpp>

#include <cstdio>
#include <exception>
#include <new>

int main(int argc, char** argv) {
  CLI::App app{
      "pathview: an interactive progressive path tracer.\n"
      "Run with no subcommand to open the viewer on the bundled Cornell box."};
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

  try {
    app.parse(argc, argv);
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
