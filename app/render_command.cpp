#include "render_command.h"

#include "error_estimate.h"
#include "image_io.h"
#include "load_obj.h"
#include "progress.h"
#include "renderer.h"
#include "report.h"

#include <cstdio>
#include <iostream>

namespace pv {

void add_render_command(CLI::App& app, RenderCommand& cmd) {
  CLI::App* sub = app.add_subcommand("render", "Render a scene headless to image files");
  add_scene_options(*sub, cmd.scene, /*scene_required=*/true);
  sub->add_option("--out,-o", cmd.outputs,
                  "Output image; .exr and .pfm are linear HDR, .png is tonemapped sRGB. Repeat for several")
      ->required()
      ->type_name("FILE");
  sub->add_flag("--json", cmd.json, "Print the summary as one JSON object on stdout");
}

int run_render(const RenderCommand& cmd) {
  const SceneOptions& o = cmd.scene;
  if (auto err = validate(o.settings)) {
    std::fprintf(stderr, "pathview render: %s\n", err->c_str());
    return 2;
  }
  for (const std::string& out : cmd.outputs) {
    try {
      image_format_of(out);
    } catch (const ImageError& e) {
      std::fprintf(stderr, "pathview render: %s\n", e.what());
      return 2;
    }
  }

  std::shared_ptr<const PreparedScene> prepared;
  try {
    prepared = prepare_scene(load_obj(o.scene_path));
  } catch (const SceneError& e) {
    std::fprintf(stderr, "pathview render: %s\n", e.what());
    return 2;
  }
  std::vector<std::string> warnings = prepared->scene.warnings;
  const bool has_emitters = !prepared->lights.empty();
  if (const auto notice = automatic_environment_notice(o.settings, has_emitters))
    std::fprintf(stderr, "note: %s\n", notice->c_str());
  const EnvironmentKind env = resolve_environment(o.settings, has_emitters);
  if (!has_emitters && env != EnvironmentKind::map && env != EnvironmentKind::sky &&
      o.settings.light_sampling != LightSampling::bsdf)
    warnings.push_back("scene has no emitters: light sampling is skipped");

  const CameraSpec camera = resolve_camera(o, prepared->scene);
  if (auto err = validate(camera)) {
    std::fprintf(stderr, "pathview render: camera: %s\n", err->c_str());
    return 2;
  }
  for (const std::string& w : warnings) std::fprintf(stderr, "warning: %s\n", w.c_str());

  std::unique_ptr<Renderer> made;
  try {
    made = std::make_unique<Renderer>(prepared, o.settings, camera);
  } catch (const EnvironmentError& e) {
    std::fprintf(stderr, "pathview render: %s\n", e.what());
    return 2;
  }
  Renderer& renderer = *made;
  renderer.set_path_length_stats(cmd.json);  // the JSON's energy-by-length table
  if (const EnvironmentImage* map = renderer.environment() ? renderer.environment()->image() : nullptr; map && map->replaced) {
    warnings.push_back("env map '" + map->path + "': " + std::to_string(map->replaced) +
                       " NaN, infinite or negative values set to 0");
    std::fprintf(stderr, "warning: %s\n", warnings.back().c_str());
  }
  ProgressBar progress("render", o.settings.spp);
  for (int i = 0; i < o.settings.spp; ++i) {
    renderer.render_pass();
    progress.update(i + 1);
  }
  progress.finish();

  const Film& film = renderer.film();
  Image image{film.width(), film.height(), film.mean_image()};
  int status = 0;
  for (const std::string& out : cmd.outputs) {
    try {
      write_image(out, image);
    } catch (const ImageError& e) {
      std::fprintf(stderr, "pathview render: %s\n", e.what());
      status = 1;
    }
  }

  const RenderReport report = make_report(renderer, o.scene_path, cmd.outputs, warnings);
  if (cmd.json) std::cout << to_json(report).dump(2) << std::endl;
  else std::fprintf(stderr, "%s\n", summary_line(report).c_str());
  return status;
}

}  // namespace pv
