// The command line as a user meets it: help, bad options (exit 2), outputs in
// every format, --json, and file formats read back.
#include "bench_command.h"
#include "cli_options.h"
#include "merge_command.h"
#include "render_command.h"
#include "view_command.h"
#include "base/lane_isa.h"
#include "scene/embree_scene.h"
#include "film/image_io.h"
#include "render/settings.h"
#include "film/tonemap.h"
#include "test_util.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <fstream>
#include <set>

#include <stb_image.h>

namespace pv {
namespace {

using test::run_command;
using test::TempDir;

std::string cornell() { return std::string(PATHVIEW_ASSETS_DIR) + "/cornell-box/cornell-box.obj"; }
std::string exe() { return test::pathview_exe(); }

// Every value of every enum the command line names has its own name, and
// the name parses back to it (the names live in one table per enum).
template <NamedEnum E>
void expect_names_round_trip(std::initializer_list<E> values) {
  std::set<std::string> names;
  for (E v : values) {
    const std::string name = to_string(v);
    EXPECT_NE(name, "?");
    EXPECT_TRUE(names.insert(name).second) << name << " names two values";
    EXPECT_EQ(parse_enum<E>(name), std::optional<E>(v)) << name;
  }
  EXPECT_EQ(parse_enum<E>("no-such-name"), std::nullopt);
  EXPECT_EQ(enum_name_list<E>().size(), values.size()) << "a value without a name, or a name listed twice";
}

TEST(Cli, EveryEnumValueHasANameThatParsesBack) {
  expect_names_round_trip({FilterType::box, FilterType::tent, FilterType::gaussian});
  expect_names_round_trip({SamplerKind::independent, SamplerKind::sobol});
  expect_names_round_trip({PathLoop::scalar, PathLoop::batch});
  expect_names_round_trip({LightSampling::bsdf, LightSampling::nee, LightSampling::mis, LightSampling::bdpt});
  expect_names_round_trip({Tonemap::none, Tonemap::reinhard, Tonemap::aces});
  expect_names_round_trip({BvhQuality::low, BvhQuality::medium, BvhQuality::high});
  expect_names_round_trip({RayBatchCall::packet8, RayBatchCall::packet16});
  expect_names_round_trip(
      {EnvironmentKind::constant, EnvironmentKind::map, EnvironmentKind::sky, EnvironmentKind::automatic});
}

// The options scene_arguments gives, parsed by the command line's own options.
SceneOptions parse_scene_arguments(const std::vector<std::string>& args) {
  CLI::App app;
  SceneOptions o;
  add_scene_options(app, o, /*scene_required=*/true);
  std::vector<std::string> words{"scene.obj"};
  words.insert(words.end(), args.begin(), args.end());
  std::reverse(words.begin(), words.end());  // CLI11 takes a vector last word first
  app.parse(words);
  return o;
}

std::set<std::string> option_names(const std::vector<std::string>& args) {
  std::set<std::string> names;
  for (const std::string& a : args)
    if (a.rfind("--", 0) == 0) names.insert(a);
  return names;
}

// The camera in full, the seed, and only the settings that differ from the
// command line's defaults (so that a build older than an option still parses
// the command); parsed back they give the same settings and camera.
TEST(Cli, SceneArgumentsGiveTheNonDefaultSettingsAndParseBack) {
  const CameraSpec c{vec3(0.1f, 1.0f / 3.0f, -2.5f), vec3(1e-3f, 0.7f, 3.0f), vec3(0.0f, 1.0f, 0.1f), 37.123457f};
  const std::vector<std::string> plain = scene_arguments(default_app_settings(), c);
  EXPECT_EQ(option_names(plain), (std::set<std::string>{"--eye", "--target", "--up", "--fov", "--seed"}));
  // A lens adds its radius and focus distance, which parse back.
  CameraSpec lens = c;
  lens.aperture = 2.5f;
  lens.focus_distance = 7.25f;
  const SceneOptions lens_options = parse_scene_arguments(scene_arguments(default_app_settings(), lens));
  EXPECT_EQ(lens_options.aperture, std::optional<float>(2.5f));
  EXPECT_EQ(lens_options.focus_distance, std::optional<float>(7.25f));

  RenderSettings s = default_app_settings();
  s.light_sampling = LightSampling::nee;
  s.rr_alpha = 0.4f;
  s.rr_start = 1;
  s.max_bounces = 7;
  s.min_bounces = 2;
  s.filter = FilterType::tent;
  s.sampler = SamplerKind::independent;  // not the default
  s.path_loop = PathLoop::scalar;
  s.threads = 3;
  s.seed = 42;
  s.env_kind = EnvironmentKind::sky;
  s.sun_elevation = 30.0f;
  s.turbidity = 5.5f;
  EmbreeOptions embree;
  embree.robust = true;
  embree.quality = BvhQuality::medium;
  const std::vector<std::string> args = scene_arguments(s, c, embree);
  EXPECT_EQ(option_names(args),
            (std::set<std::string>{"--eye", "--target", "--up", "--fov", "--light-sampling", "--rr", "--rr-start",
                                   "--max-bounces", "--min-bounces", "--filter", "--sampler", "--path-loop", "--env",
                                   "--sun-elevation", "--turbidity", "--robust-traversal", "--bvh-quality",
                                   "--threads", "--seed"}));
  const SceneOptions o = parse_scene_arguments(args);
  EXPECT_EQ(o.settings, s);
  EXPECT_EQ(o.eye, std::optional<vec3>(c.eye));
  EXPECT_EQ(o.target, std::optional<vec3>(c.target));
  EXPECT_EQ(o.up, std::optional<vec3>(c.up));
  EXPECT_EQ(o.fov, std::optional<float>(c.fov_y_deg));
  EXPECT_EQ(o.embree.robust, std::optional<bool>(true));
  EXPECT_EQ(o.embree.quality, std::optional<BvhQuality>(BvhQuality::medium));

  // A map (a path with a space is one argument), turned and scaled; a constant.
  RenderSettings m = default_app_settings();
  ASSERT_EQ(apply_environment(m, "/tmp/a sky/dome.hdr"), std::nullopt);
  m.env_rotate = 90.0f;
  m.env_scale = 2.0f;
  EXPECT_EQ(parse_scene_arguments(scene_arguments(m, c)).settings, m);
  RenderSettings k = default_app_settings();
  ASSERT_EQ(apply_environment(k, "0.5,0.25,0"), std::nullopt);
  EXPECT_EQ(parse_scene_arguments(scene_arguments(k, c)).settings, k);
}

// PATHVIEW_ISA caps the SIMD level (core/base/lane_isa.h): a level's name
// runs; any other value, or a level the CPU lacks, stops pathview before
// it does anything else, with exit status 2 and the reason.
TEST(Cli, PathviewIsaIsCheckedFirst) {
  for (LaneIsa isa : runnable_lane_isas()) {
    const auto r = run_command(std::string("PATHVIEW_ISA=") + lane_isa_name(isa) + " " + exe() + " render --help");
    EXPECT_EQ(r.status, 0) << lane_isa_name(isa) << ": " << r.err;
  }
  const auto bad = run_command("PATHVIEW_ISA=avx3 " + exe() + " render --help");
  EXPECT_EQ(bad.status, 2);
  EXPECT_NE(bad.err.find("pathview: error: PATHVIEW_ISA=avx3: expected scalar, avx2 or avx512"), std::string::npos)
      << bad.err;
  EXPECT_EQ(bad.out, "");
}

TEST(Cli, HelpDocumentsEveryRenderOption) {
  const auto top = run_command(exe() + " --help");
  EXPECT_EQ(top.status, 0);
  for (const char* word : {"render", "view", "bench"}) EXPECT_NE(top.out.find(word), std::string::npos) << word;
  const auto r = run_command(exe() + " render --help");
  EXPECT_EQ(r.status, 0);
  for (const char* opt : {"--out", "--width", "--height", "--spp", "--eye", "--target", "--up", "--fov", "--nee",
                          "--rr", "--rr-start", "--max-bounces", "--filter", "--env", "--env-rotate", "--env-scale", "--sun-elevation",
                          "--sun-azimuth", "--turbidity", "--sampler", "--path-loop", "--seed", "--threads", "--robust-traversal",
                          "--bvh-quality", "--shard", "--json", "--target-error", "--time"})
    EXPECT_NE(r.out.find(opt), std::string::npos) << opt;
}

// pathview's command line as main builds it.
struct Commands {
  CLI::App app;
  RenderCommand render;
  ViewCommand view;
  BenchCommand bench;
  MergeCommand merge;
  Commands() {
    app.set_help_all_flag("--help-all", "Show help for every subcommand");
    app.require_subcommand(0, 1);
    add_render_command(app, render);
    add_view_command(app, view);
    add_bench_command(app, bench);
    add_merge_command(app, merge);
  }
};

using Words = std::vector<std::string>;

// `pathview SCENE [options]` and `pathview [options]` are `pathview view ...`;
// subcommands and the top level's help are left alone.
TEST(Cli, SceneOrOptionsWithoutASubcommandMeanView) {
  TempDir dir;
  const std::string plain_file = dir.write("scene", "v 0 0 0\n");
  struct Case {
    Words args, expect;
  };
  const std::vector<Case> cases = {
      {{}, {}},
      {{"assets/veach-mis/veach-mis.obj"}, {"view", "assets/veach-mis/veach-mis.obj"}},
      {{"x.obj", "--width", "640"}, {"view", "x.obj", "--width", "640"}},
      {{"scene.gltf"}, {"view", "scene.gltf"}},  // the viewer says what it cannot read
      {{"models/scene"}, {"view", "models/scene"}},
      {{plain_file}, {"view", plain_file}},
      {{"--script", "shot.txt"}, {"view", "--script", "shot.txt"}},
      {{"--width", "640"}, {"view", "--width", "640"}},
      {{"--width=640"}, {"view", "--width=640"}},
      {{"view", "x.obj"}, {"view", "x.obj"}},
      {{"render", "x.obj", "--out", "a.png"}, {"render", "x.obj", "--out", "a.png"}},
      {{"bench", "x.obj", "--out", "d"}, {"bench", "x.obj", "--out", "d"}},
      {{"merge", "a.exr"}, {"merge", "a.exr"}},
      {{"--help"}, {"--help"}},
      {{"-h"}, {"-h"}},
      {{"--help-all"}, {"--help-all"}},
  };
  Commands c;
  for (const Case& k : cases) {
    const CommandWords w = with_default_subcommand(c.app, k.args);
    EXPECT_EQ(w.error, "") << k.args.size();
    EXPECT_EQ(w.args, k.expect) << (k.args.empty() ? "" : k.args[0]);
  }

  // A word that is no subcommand and cannot be a scene is a mistyped subcommand.
  const CommandWords typo = with_default_subcommand(c.app, {"rendr", "x.obj"});
  EXPECT_EQ(typo.error,
            "unknown subcommand 'rendr'; did you mean 'render'? (subcommands: render, view, bench, merge; or a scene "
            "file, e.g. scene.obj, to view)");
  EXPECT_NE(with_default_subcommand(c.app, {"bnch"}).error.find("; did you mean 'bench'?"), std::string::npos);
  const CommandWords far = with_default_subcommand(c.app, {"frobnicate"});
  EXPECT_EQ(far.error.rfind("unknown subcommand 'frobnicate' (subcommands: ", 0), 0u) << far.error;
}

// What the words with "view" put first parse to: the view command's options.
TEST(Cli, SceneWithoutASubcommandParsesAsView) {
  Commands c;
  CommandWords w = with_default_subcommand(c.app, {"x.obj", "--width", "640", "--spp", "8", "--script", "s.txt"});
  ASSERT_EQ(w.error, "");
  std::reverse(w.args.begin(), w.args.end());  // CLI11 takes a vector last word first
  c.app.parse(w.args);
  EXPECT_TRUE(c.app.got_subcommand("view"));
  EXPECT_EQ(c.view.scene.scene_path, "x.obj");
  EXPECT_EQ(c.view.scene.settings.width, 640);
  EXPECT_EQ(c.view.scene.settings.spp, 8);
  EXPECT_TRUE(c.view.stop_at_spp);
  EXPECT_EQ(c.view.script, "s.txt");
}

// The same through the executable, where no window is needed: errors the
// viewer reports before it opens one, and the help.
TEST(Cli, PathviewWithoutASubcommandRunsTheViewer) {
  TempDir dir;
  const std::string no_display = "env -u DISPLAY -u WAYLAND_DISPLAY " + exe();
  const auto missing = run_command(no_display + " " + (dir.path() / "missing.obj").string() + " --width 64");
  EXPECT_EQ(missing.status, 2) << missing.err;
  EXPECT_NE(missing.err.find("pathview view: " + (dir.path() / "missing.obj").string() + ": no such file"),
            std::string::npos)
      << missing.err;
  const auto width = run_command(no_display + " --width 0");
  EXPECT_EQ(width.status, 2) << width.err;
  EXPECT_NE(width.err.find("--width: must be between 1 and 16384, got 0"), std::string::npos) << width.err;
  const std::string script = dir.write("script.txt", "spin 3\n");
  const auto bad_script = run_command(no_display + " " + cornell() + " --script " + script);
  EXPECT_EQ(bad_script.status, 2) << bad_script.err;
  EXPECT_NE(bad_script.err.find("script.txt:1: unknown command 'spin'"), std::string::npos) << bad_script.err;
  const auto no_window = run_command(no_display + " " + cornell());
  EXPECT_EQ(no_window.status, 2) << no_window.err;
  EXPECT_NE(no_window.err.find("pathview view: cannot open a window"), std::string::npos) << no_window.err;

  const auto typo = run_command(exe() + " rendr " + cornell());
  EXPECT_EQ(typo.status, 2);
  EXPECT_NE(typo.err.find("pathview: unknown subcommand 'rendr'; did you mean 'render'?"), std::string::npos)
      << typo.err;
  EXPECT_EQ(typo.err.find("cannot open a window"), std::string::npos) << typo.err;

  const auto help = run_command(exe() + " --help");
  EXPECT_EQ(help.status, 0) << help.err;
  EXPECT_NE(help.out.find("pathview view [SCENE]"), std::string::npos) << help.out;
  const auto all = run_command(exe() + " --help-all");
  EXPECT_EQ(all.status, 0) << all.err;
  for (const char* word : {"--script", "--out", "--shard", "--baseline"})
    EXPECT_NE(all.out.find(word), std::string::npos) << word;
}

TEST(Cli, BadInputExitsWithStatusTwoAndOneClearLine) {
  TempDir dir;
  const std::string out = (dir.path() / "x.png").string();
  struct Case {
    std::string args, expect;
  };
  const std::vector<Case> cases = {
      {"render " + cornell() + " --out " + out + " --spp 0", "--spp"},
      {"render " + cornell() + " --out " + out + " --nee maybe", "--nee"},
      {"render " + cornell() + " --out " + out + " --filter sinc", "--filter"},
      {"render " + cornell() + " --out " + out + " --sampler halton", "--sampler"},
      {"render " + cornell() + " --out " + out + " --path-loop simd", "--path-loop"},
      {"render " + cornell() + " --out " + out + " --eye 1,2", "--eye"},
      {"render " + cornell() + " --out " + out + " --rr 1.5", "--rr"},
      {"render " + cornell() + " --out " + out + " --max-bounces -1 --rr 0", "unlimited"},
      {"render " + cornell() + " --out " + out + " --eye 278,273,279.6", "coincide"},
      {"render " + cornell() + " --out " + (dir.path() / "x.tiff").string(), "unknown image format"},
      {"render " + cornell(), "--out"},
      {"render /nonexistent.obj --out " + out, "no such file"},
      {"render " + cornell() + " --out " + out + " --bogus", "bogus"},
      {"frobnicate", "frobnicate"},
      {"render " + cornell() + " --out " + out + " --env 1,-1,0", "non-negative"},
      {"render " + cornell() + " --out " + out + " --env map.jpg", ".hdr/.exr/.pfm"},
      {"render " + cornell() + " --out " + out + " --env /no/such/map.exr", "'/no/such/map.exr': no such file"},
      {"render " + cornell() + " --out " + out + " --env sky --sun-elevation 95", "between 0 and 90"},
      {"render " + cornell() + " --out " + out + " --env sky --turbidity 1", "between 2 and 10"},
      {"render " + cornell() + " --out " + out + " --env-scale -1", "at least 0"},
      // Ranges in words, not as the limits of double in full.
      {"render " + cornell() + " --out " + out + " --spp -1", "--spp: must be at least 1, got -1"},
      {"render " + cornell() + " --out " + out + " --width 0", "--width: must be between 1 and 16384, got 0"},
      {"render " + cornell() + " --out " + out + " --threads x", "expected a number, got 'x'"},
      // The lens: a radius of at least 0, a focus distance above 0, numbers.
      {"render " + cornell() + " --out " + out + " --aperture -1", "--aperture: must be at least 0, got -1"},
      {"render " + cornell() + " --out " + out + " --aperture nan", "--aperture: expected a number, got 'nan'"},
      {"render " + cornell() + " --out " + out + " --aperture 5 --focus-distance 0",
       "--focus-distance: must be greater than 0, got 0"},
      {"render " + cornell() + " --out " + out + " --focus-distance -3", "--focus-distance: must be greater than 0"},
      {"render " + cornell() + " --out " + out + " --focus-distance NaN", "expected a number, got 'NaN'"},
      {"render " + cornell() + " --out " + out + " --focus-distance inf", "expected a number, got 'inf'"},
  };
  for (const Case& c : cases) {
    const auto r = run_command(exe() + " " + c.args);
    EXPECT_EQ(r.status, 2) << c.args << "\n" << r.err;
    EXPECT_NE(r.err.find(c.expect), std::string::npos) << c.args << "\n" << r.err;
  }
}

TEST(Cli, RenderWritesEveryFormatAndJson) {
  TempDir dir;
  const auto p = [&](const char* n) { return (dir.path() / n).string(); };
  const auto r = run_command(exe() + " render " + cornell() + " --width 24 --height 16 --spp 2 --json --out " +
                             p("a.exr") + " --out " + p("a.pfm") + " --out " + p("a.png"));
  ASSERT_EQ(r.status, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j.at("spp").get<int>(), 2);
  EXPECT_EQ(j.at("paths").get<int>(), 24 * 16 * 2);
  EXPECT_EQ(j.at("nonfinite_samples").get<int>(), 0);
  EXPECT_GT(j.at("rays_per_second").get<double>(), 0.0);
  EXPECT_GT(j.at("shadow_rays").get<int>(), 0);
  EXPECT_EQ(j.at("outputs").size(), 3u);
  EXPECT_TRUE(j.at("warnings").is_array());
  EXPECT_EQ(j.at("settings").at("width").get<int>(), 24);
  EXPECT_EQ(j.at("settings").at("sampler").get<std::string>(), "sobol");  // the default
  EXPECT_NE(r.err.find("spp"), std::string::npos) << "progress bar on stderr";

  const Image exr = read_image(p("a.exr"));
  const Image pfm = read_image(p("a.pfm"));
  ASSERT_EQ(exr.width, 24);
  ASSERT_EQ(exr.height, 16);
  ASSERT_EQ(pfm.pixels.size(), exr.pixels.size());
  for (size_t i = 0; i < exr.pixels.size(); ++i) ASSERT_EQ(exr.pixels[i], pfm.pixels[i]) << i;
  EXPECT_GT(std::filesystem::file_size(p("a.png")), 100u);

  const auto plain = run_command(exe() + " render " + cornell() + " --width 8 --height 8 --spp 1 --out " + p("b.exr"));
  ASSERT_EQ(plain.status, 0);
  EXPECT_TRUE(plain.out.empty());
  EXPECT_NE(plain.err.find("Mpaths/s"), std::string::npos);
  EXPECT_NE(plain.err.find("non-finite"), std::string::npos);
}

// --sampler sobol renders (the JSON names it) a different image of the same
// scene; the same command again gives the same bytes.
TEST(Cli, SobolSamplerIsChosenByName) {
  TempDir dir;
  const auto p = [&](const char* n) { return (dir.path() / n).string(); };
  const std::string args = " render " + cornell() + " --width 16 --height 16 --spp 4 --seed 3 --json";
  const auto a = run_command(exe() + args + " --sampler sobol --out " + p("a.pfm"));
  const auto b = run_command(exe() + args + " --sampler sobol --out " + p("b.pfm"));
  const auto c = run_command(exe() + args + " --sampler independent --out " + p("c.pfm"));
  ASSERT_EQ(a.status, 0) << a.err;
  ASSERT_EQ(c.status, 0) << c.err;
  EXPECT_EQ(nlohmann::json::parse(a.out).at("settings").at("sampler").get<std::string>(), "sobol");
  EXPECT_EQ(read_image(p("a.pfm")).pixels, read_image(p("b.pfm")).pixels);
  EXPECT_NE(read_image(p("a.pfm")).pixels, read_image(p("c.pfm")).pixels);
}

// --path-loop scalar and batch (the default) are named in the JSON and
// render the same image, byte for byte, with Embree holding triangles
// (--quads off; its single-ray and packet quad kernels round differently).
// The Cornell box's faces are quads: Embree holds quads by default.
TEST(Cli, BatchPathLoopRendersTheSameImage) {
  TempDir dir;
  const auto p = [&](const char* n) { return (dir.path() / n).string(); };
  const std::string args = " render " + cornell() + " --width 24 --height 20 --spp 2 --seed 5 --json";
  const auto a = run_command(exe() + args + " --quads off --out " + p("a.pfm"));
  const auto b = run_command(exe() + args + " --quads off --path-loop scalar --out " + p("b.pfm"));
  const auto c = run_command(exe() + args + " --out " + p("c.pfm"));
  ASSERT_EQ(a.status, 0) << a.err;
  ASSERT_EQ(b.status, 0) << b.err;
  ASSERT_EQ(c.status, 0) << c.err;
  EXPECT_EQ(nlohmann::json::parse(a.out).at("settings").at("path_loop").get<std::string>(), "batch");
  EXPECT_EQ(nlohmann::json::parse(b.out).at("settings").at("path_loop").get<std::string>(), "scalar");
  EXPECT_FALSE(nlohmann::json::parse(a.out).at("quads").get<bool>());
  EXPECT_TRUE(nlohmann::json::parse(c.out).at("quads").get<bool>());
  EXPECT_EQ(read_image(p("a.pfm")).pixels, read_image(p("b.pfm")).pixels);
}

// A scene without emitters: the sky by default, with one notice; --env picks
// a map or black; the JSON names the environment.
TEST(Cli, EnvironmentDefaultsToTheSkyWithoutEmitters) {
  TempDir dir;
  const std::string obj = dir.write("quad.obj", "v -1 0 -1\nv 1 0 -1\nv 1 0 1\nv -1 0 1\nf 1 3 2\nf 1 4 3\n");
  const std::string common = " --width 16 --height 16 --spp 4 --eye 0,2,3 --target 0,0,0 --json --out ";
  const auto sky = run_command(exe() + " render " + obj + common + (dir.path() / "sky.exr").string());
  ASSERT_EQ(sky.status, 0) << sky.err;
  EXPECT_NE(sky.err.find("lit by the built-in sun and sky"), std::string::npos) << sky.err;
  EXPECT_EQ(sky.err.find("light sampling is skipped"), std::string::npos) << sky.err;
  const auto j = nlohmann::json::parse(sky.out);
  EXPECT_EQ(j.at("settings").at("env_kind").get<std::string>(), "automatic");
  EXPECT_GT(j.at("shadow_rays").get<int>(), 0) << "the sky is light-sampled";
  const Image lit = read_image((dir.path() / "sky.exr").string());
  double mean = 0.0;
  for (const vec3& p : lit.pixels) mean += luminance(p) / double(lit.pixels.size());
  EXPECT_GT(mean, 0.05);

  const auto black = run_command(exe() + " render " + obj + common + (dir.path() / "black.exr").string() + " --env 0,0,0");
  ASSERT_EQ(black.status, 0) << black.err;
  EXPECT_EQ(black.err.find("sun and sky"), std::string::npos) << "no notice when --env is given";
  for (const vec3& p : read_image((dir.path() / "black.exr").string()).pixels) ASSERT_EQ(p, vec3(0.0f));

  const std::string map = std::string(PATHVIEW_ASSETS_DIR) + "/env/kiara_1_dawn_512.exr";
  const auto mapped = run_command(exe() + " render " + obj + common + (dir.path() / "map.exr").string() + " --env " + map +
                                  " --env-rotate 45 --env-scale 2");
  ASSERT_EQ(mapped.status, 0) << mapped.err;
  const auto jm = nlohmann::json::parse(mapped.out);
  EXPECT_EQ(jm.at("settings").at("env_map").get<std::string>(), map);
  EXPECT_EQ(jm.at("settings").at("env_scale").get<float>(), 2.0f);
}

// Embree's robust mode: decided per scene (off for the Cornell box, on for a
// triangle a few float steps across far from the origin), forced either way
// by --robust-traversal, and named in the JSON.
TEST(Cli, RobustTraversalIsDecidedPerSceneOrForced) {
  TempDir dir;
  const auto robust = [&](const std::string& scene, const std::string& extra) {
    const auto r = run_command(exe() + " render " + scene + " --width 8 --height 8 --spp 1 --json --out " +
                               (dir.path() / "r.exr").string() + extra);
    EXPECT_EQ(r.status, 0) << r.err;
    return nlohmann::json::parse(r.out).at("robust_traversal").get<bool>();
  };
  EXPECT_FALSE(robust(cornell(), ""));
  EXPECT_TRUE(robust(cornell(), " --robust-traversal on"));
  EXPECT_FALSE(robust(cornell(), " --robust-traversal auto"));
  // 0.005 wide at 2000 units: about 20 float steps across.
  const std::string sliver = dir.write("sliver.obj", "v 2000 0 0\nv 2000.005 0 0\nv 2000 0.005 0\nf 1 2 3\n");
  const std::string cam = " --eye 2000,0,1 --target 2000,0,0";
  EXPECT_TRUE(robust(sliver, cam));
  EXPECT_FALSE(robust(sliver, cam + " --robust-traversal off"));
  // The BVH build: high unless asked otherwise.
  const auto quality = [&](const std::string& extra) {
    const auto r = run_command(exe() + " render " + cornell() + " --width 8 --height 8 --spp 1 --json --out " +
                               (dir.path() / "q.exr").string() + extra);
    EXPECT_EQ(r.status, 0) << r.err;
    return nlohmann::json::parse(r.out).at("bvh_quality").get<std::string>();
  };
  EXPECT_EQ(quality(""), "high");
  EXPECT_EQ(quality(" --bvh-quality medium"), "medium");
  EXPECT_EQ(quality(" --bvh-quality low"), "low");
  const auto bad = run_command(exe() + " render " + cornell() + " --robust-traversal maybe --out " +
                               (dir.path() / "b.exr").string());
  EXPECT_EQ(bad.status, 2);
  EXPECT_NE(bad.err.find("--robust-traversal"), std::string::npos) << bad.err;
}

// An output that cannot be written is found before rendering: exit 2 at
// once, no progress bar, no summary, and no other output written.
TEST(Cli, UnwritableOutputFailsBeforeRendering) {
  TempDir dir;
  const std::string good = (dir.path() / "good.png").string();
  const std::string file = dir.write("file.txt", "not a folder\n");
  struct Case {
    std::string out, expect;
  };
  const std::vector<Case> cases = {
      {"/no/such/dir/x.png", "folder '/no/such/dir' does not exist"},
      {file + "/x.png", "is not a folder"},
      {dir.path().string(), "unknown image format"},
  };
  std::filesystem::create_directory(dir.path() / "taken.png");
  const std::vector<Case> more = {{(dir.path() / "taken.png").string(), "is a folder"}};
  for (const std::vector<Case>* list : {&cases, &more}) {
    for (const Case& c : *list) {
      const auto r = run_command(exe() + " render " + cornell() + " --width 64 --height 64 --spp 4 --out " + good +
                                 " --out " + c.out);
      EXPECT_EQ(r.status, 2) << c.out << "\n" << r.err;
      EXPECT_NE(r.err.find(c.expect), std::string::npos) << c.out << "\n" << r.err;
      EXPECT_EQ(r.err.find("spp"), std::string::npos) << "no progress bar: nothing was rendered\n" << r.err;
      EXPECT_EQ(r.err.find("Mpaths/s"), std::string::npos) << "no summary\n" << r.err;
      EXPECT_FALSE(std::filesystem::exists(good)) << c.out;
    }
  }
  for (const auto& e : std::filesystem::directory_iterator(dir.path()))
    EXPECT_EQ(e.path().filename().string().find(".probe"), std::string::npos) << "no probe file left behind";
}

// A write that fails at the end (here the file size limit, as a full disk
// would) names the file and exits 1; the outputs after it are still written.
TEST(Cli, FailedWriteAtTheEndStillWritesTheOtherOutputs) {
  TempDir dir;
  const std::string obj = dir.write("quad.obj", "v -1 0 -1\nv 1 0 -1\nv 1 0 1\nv -1 0 1\nf 1 3 2\nf 1 4 3\n");
  const std::string big = (dir.path() / "big.pfm").string(), small = (dir.path() / "small.png").string();
  // A black 64 x 64 image: 49 KiB as PFM, well under 1 KiB as PNG. dash's
  // ulimit -f counts 512-byte blocks; with SIGXFSZ ignored write() says EFBIG.
  const auto r = run_command("trap '' XFSZ; ulimit -f 16; exec " + exe() + " render " + obj +
                             " --width 64 --height 64 --spp 1 --env 0,0,0 --out " + big + " --out " + small);
  EXPECT_EQ(r.status, 1) << r.err;
  EXPECT_NE(r.err.find(big + ": write failed: File too large"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("Mpaths/s"), std::string::npos) << "the summary is still printed\n" << r.err;
  EXPECT_FALSE(std::filesystem::exists(big));
  ASSERT_TRUE(std::filesystem::exists(small));
  EXPECT_GT(std::filesystem::file_size(small), 50u);
  int w = 0, h = 0, n = 0;
  unsigned char* px = stbi_load(small.c_str(), &w, &h, &n, 3);
  ASSERT_NE(px, nullptr);
  EXPECT_EQ(w, 64);
  EXPECT_EQ(h, 64);
  for (int i = 0; i < w * h * 3; ++i) ASSERT_EQ(px[i], 0) << i;
  stbi_image_free(px);
  for (const auto& e : std::filesystem::directory_iterator(dir.path()))
    EXPECT_EQ(e.path().filename().string().find(".tmp"), std::string::npos) << "no temporary left behind";
}

// An image bigger than the memory available is refused before anything is
// allocated. PATHVIEW_MEMORY_LIMIT_BYTES stands in for the machine's figure.
TEST(Cli, TooLargeImageIsRefusedWithNeedAndAvailable) {
  TempDir dir;
  const std::string out = (dir.path() / "x.exr").string();
  const auto r = run_command("PATHVIEW_MEMORY_LIMIT_BYTES=1000000 " + exe() + " render " + cornell() +
                             " --width 16384 --height 16384 --out " + out);
  EXPECT_EQ(r.status, 2) << r.err;
  EXPECT_NE(r.err.find("a 16384 x 16384 image needs"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("(film 25.0 GiB"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("but 976.6 KiB is available"), std::string::npos) << r.err;
  EXPECT_EQ(r.err.find("spp"), std::string::npos) << r.err;
  EXPECT_FALSE(std::filesystem::exists(out));

  const auto fits = run_command("PATHVIEW_MEMORY_LIMIT_BYTES=1000000 " + exe() + " render " + cornell() +
                                " --width 16 --height 16 --spp 1 --out " + out);
  EXPECT_EQ(fits.status, 0) << fits.err;
}

// Past the check, a failed allocation is said in words. The check is told
// there is plenty; the address-space limit makes the film's allocation fail.
TEST(Cli, FailedAllocationIsReportedInWords) {
  if (test::quick_tests()) GTEST_SKIP() << "sanitizers reserve more address space than the limit";
  TempDir dir;
  const auto r = run_command("ulimit -v 4000000; PATHVIEW_MEMORY_LIMIT_BYTES=1000000000000000 exec " + exe() +
                             " render " + cornell() + " --width 16384 --height 16384 --out " +
                             (dir.path() / "x.exr").string());
  EXPECT_EQ(r.status, 1) << r.err;
  EXPECT_NE(r.err.find("pathview render: out of memory while allocating the film"), std::string::npos) << r.err;
}

TEST(ImageIo, PfmRowsRunBottomToTop) {
  TempDir dir;
  Image img{2, 3, std::vector<vec3>(6)};
  for (int y = 0; y < 3; ++y)
    for (int x = 0; x < 2; ++x) img.at(x, y) = vec3(float(y), float(x), 0.5f);
  const std::string path = (dir.path() / "g.pfm").string();
  write_pfm(path, img);
  std::ifstream f(path, std::ios::binary);
  std::string header;
  std::getline(f, header);
  EXPECT_EQ(header, "PF");
  std::getline(f, header);
  EXPECT_EQ(header, "2 3");
  std::getline(f, header);
  EXPECT_EQ(header, "-1.0");  // little endian
  float first[3];
  f.read(reinterpret_cast<char*>(first), sizeof first);
  EXPECT_EQ(first[0], 2.0f) << "the first stored row is the bottom row (y = 2)";
  const Image back = read_pfm(path);
  for (size_t i = 0; i < img.pixels.size(); ++i) EXPECT_EQ(back.pixels[i], img.pixels[i]);
}

TEST(ImageIo, FailedWriteLeavesTheOldFile) {
  TempDir dir;
  const std::string path = (dir.path() / "keep.exr").string();
  Image img{1, 1, {vec3(1.0f)}};
  write_exr(path, img);
  EXPECT_THROW(write_exr((dir.path() / "missing-dir" / "x.exr").string(), img), ImageError);
  EXPECT_THROW(write_image((dir.path() / "x.bmp").string(), img), ImageError);
  EXPECT_EQ(read_exr(path).pixels[0], vec3(1.0f));
  for (const auto& e : std::filesystem::directory_iterator(dir.path()))
    EXPECT_EQ(e.path().filename().string().find(".tmp"), std::string::npos) << "no temporary left behind";
}

}  // namespace
}  // namespace pv
