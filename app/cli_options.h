// Command line -> SceneOptions (load/open_scene.h): the options `render`,
// `view` and `bench` share, defined once.
#pragma once

#include "load/open_scene.h"
#include "render/settings.h"
#include "scene/camera.h"
#include "scene/embree_scene.h"
#include "scene/scene.h"
#include "render/setting_table.h"

#include <CLI/CLI.hpp>

#include <optional>
#include <string>
#include <vector>

namespace pv {

// Range checks with a message a user can read: "must be between 1 and
// 16384, got 0" (CLI11's own prints the limits of double in full).
CLI::Validator between(double lo, double hi);
CLI::Validator at_least(double lo);

// Adds the scene option and one option per setting row (setting_table.h)
// to a (sub)command.
void add_scene_options(CLI::App& cmd, SceneOptions& o, bool scene_required);

// The options after the scene that give a `render` or `bench` command line
// this camera (in full), these settings and the Embree choices that were
// forced (`embree`), as an argument vector. A setting is given only where it
// differs from the command line's default (the seed always), so that a build
// older than an option still parses the command while that option is left at
// its default. Width, height and spp are the caller's.
std::vector<std::string> scene_arguments(const RenderSettings& s, const CameraSpec& c, const EmbreeOptions& embree = {});

// A `pathview render` command line that reproduces this view headless,
// with the Embree choices the viewer was told to force (`embree`; unset
// ones are left to render's own defaults).
std::string to_render_command(const std::string& scene_path, const RenderSettings& s, const CameraSpec& c,
                              const std::string& out = "render.exr", const EmbreeOptions& embree = {});

// --env / `set env` VALUE: "r,g,b" (constant), "sky", "auto", or a map file
// (.hdr, .exr, .pfm). Returns an error message, or nothing when applied. The
// file is only checked for its extension here; reading it is the renderer's.
std::optional<std::string> apply_environment(RenderSettings& s, const std::string& value);
// The settings' environment as --env would take it back.
std::string format_environment(const RenderSettings& s);

// Applies a checked value (parse_setting) of a row that RenderSettings
// keeps: its field, the --nee alias, or --env (an error only for --env).
// The camera's and Embree's rows are their users'.
std::optional<std::string> apply_render_setting(const SettingRow& row, const SettingValue& v, RenderSettings& s);

}  // namespace pv
