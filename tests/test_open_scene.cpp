// open_scene: the loader chosen by the file's type, the camera from the
// scene's sidecar or framing plus the overrides, and what the scene's
// lights leave of the settings; the commands open scenes through it.
#include "load/load_obj.h"
#include "load/open_scene.h"
#include "test_util.h"

#include <gtest/gtest.h>

#include <string>

namespace pv {
namespace {

using test::TempDir;

std::string cornell() { return std::string(PATHVIEW_ASSETS_DIR) + "/cornell-box/cornell-box.obj"; }

// One grey triangle, no emitter, no sidecar.
const char* kTriangle = "v -1 0 -1\nv 1 0 -1\nv 0 0 1\nf 1 2 3\n";

// The SceneError open_scene throws for these options, or "" if it opens.
std::string open_error(const SceneOptions& o) {
  try {
    open_scene(o);
  } catch (const SceneError& e) {
    return e.what();
  }
  return "";
}

SceneOptions options_for(const std::string& path) {
  SceneOptions o;
  o.scene_path = path;
  return o;
}

TEST(OpenScene, UnknownFileTypeIsAClearError) {
  TempDir dir;
  // OBJ text under another name: the extension decides, not the content.
  const std::string xyz = dir.write("scene.xyz", kTriangle);
  EXPECT_EQ(open_error(options_for(xyz)), xyz + ": unsupported scene format '.xyz' (pathview reads .obj, .gltf, .glb)");
  const std::string bare = dir.write("scene", kTriangle);
  EXPECT_EQ(open_error(options_for(bare)), bare + ": unsupported scene format (no file extension; pathview reads .obj, .gltf, .glb)");
  // A folder is named as one, whatever its name.
  EXPECT_EQ(open_error(options_for(dir.path().string())), dir.path().string() + ": is a directory, not a scene file");
  // The check before the viewer's window opens says the same, and the file
  // checks of the loader.
  try {
    check_scene_path(xyz);
    ADD_FAILURE() << "check_scene_path accepted " << xyz;
  } catch (const SceneError& e) {
    EXPECT_EQ(std::string(e.what()), open_error(options_for(xyz)));
  }
  EXPECT_NO_THROW(check_scene_path(cornell()));
  EXPECT_THROW(check_scene_path((dir.path() / "missing.obj").string()), SceneError);
  // Any case of the extension.
  const std::string upper = dir.write("scene.OBJ", kTriangle);
  EXPECT_EQ(open_error(options_for(upper)), "");
  EXPECT_EQ(open_scene(options_for(upper)).prepared->scene.triangles.size(), 1u);
}

TEST(OpenScene, CommandsRefuseAnUnknownFileTypeWithStatusTwo) {
  TempDir dir;
  const std::string xyz = dir.write("scene.xyz", kTriangle);
  const std::string out = (dir.path() / "x.png").string();
  const std::string message = xyz + ": unsupported scene format '.xyz' (pathview reads .obj, .gltf, .glb)";
  const auto render = test::run_command(test::pathview_exe() + " render " + xyz + " --out " + out);
  EXPECT_EQ(render.status, 2) << render.err;
  EXPECT_NE(render.err.find("pathview render: " + message), std::string::npos) << render.err;
  const auto bench = test::run_command(test::pathview_exe() + " bench " + xyz + " --quick --out " +
                                       (dir.path() / "bench").string());
  EXPECT_EQ(bench.status, 2) << bench.err;
  EXPECT_NE(bench.err.find("pathview bench: " + message), std::string::npos) << bench.err;
  // The viewer says it before it opens a window (no display needed).
  const auto view = test::run_command("env -u DISPLAY -u WAYLAND_DISPLAY " + test::pathview_exe() + " view " + xyz);
  EXPECT_EQ(view.status, 2) << view.err;
  EXPECT_NE(view.err.find("pathview view: " + message), std::string::npos) << view.err;
}

TEST(OpenScene, CameraIsTheSidecarsWithTheOverridesApplied) {
  const CameraSpec sidecar = load_camera_json(camera_sidecar_path(cornell()));
  SceneOptions o = options_for(cornell());
  const CameraSpec plain = open_scene(o).camera;
  EXPECT_EQ(plain.eye, sidecar.eye);
  EXPECT_EQ(plain.target, sidecar.target);
  EXPECT_EQ(plain.up, sidecar.up);
  EXPECT_EQ(plain.fov_y_deg, sidecar.fov_y_deg);

  // Each override replaces its part only.
  o.eye = vec3(100.0f, 200.0f, -500.0f);
  o.fov = 55.0f;
  const CameraSpec moved = open_scene(o).camera;
  EXPECT_EQ(moved.eye, vec3(100.0f, 200.0f, -500.0f));
  EXPECT_EQ(moved.fov_y_deg, 55.0f);
  EXPECT_EQ(moved.target, sidecar.target);
  EXPECT_EQ(moved.up, sidecar.up);
  o.target = vec3(1.0f, 2.0f, 3.0f);
  o.up = vec3(0.0f, 0.0f, 1.0f);
  const CameraSpec all = open_scene(o).camera;
  EXPECT_EQ(all.target, vec3(1.0f, 2.0f, 3.0f));
  EXPECT_EQ(all.up, vec3(0.0f, 0.0f, 1.0f));

  // An override that leaves no camera is the scene's error.
  o.target = o.eye;
  const std::string error = open_error(o);
  EXPECT_EQ(error.rfind(cornell() + ": camera: ", 0), 0u) << error;
}

TEST(OpenScene, WithoutASidecarTheBoundsAreFramedAtTheOptionsAspectAndFov) {
  TempDir dir;
  SceneOptions o = options_for(dir.write("tri.obj", kTriangle));
  o.settings.width = 200;
  o.settings.height = 100;
  o.fov = 30.0f;
  const OpenedScene s = open_scene(o);
  const Bounds3 bounds = s.prepared->scene.bounds;
  const CameraSpec framed = frame_bounds(bounds, 30.0f, 2.0f);
  EXPECT_EQ(s.camera.eye, framed.eye);
  EXPECT_EQ(s.camera.target, framed.target);
  EXPECT_EQ(s.camera.fov_y_deg, 30.0f);
  // A wider fov frames from nearer: the overrides reach the framing.
  o.fov = 60.0f;
  const CameraSpec wide = open_scene(o).camera;
  EXPECT_EQ(wide.target, framed.target);
  EXPECT_LT(glm::length(wide.eye - wide.target), glm::length(framed.eye - framed.target));
}

TEST(OpenScene, LightsDecideTheEnvironmentAndTheLightSampling) {
  TempDir dir;
  // The Cornell box has an emitter: "automatic" stays black, light sampling as asked.
  const OpenedScene box = open_scene(options_for(cornell()));
  EXPECT_TRUE(box.has_emitters);
  EXPECT_TRUE(box.has_lights);
  EXPECT_EQ(box.environment, EnvironmentKind::constant);
  EXPECT_EQ(box.light_sampling, LightSampling::mis);
  EXPECT_FALSE(box.environment_notice);

  // No emitter: "automatic" is the sky, a light, and says so once.
  SceneOptions o = options_for(dir.write("tri.obj", kTriangle));
  o.settings.light_sampling = LightSampling::nee;
  const OpenedScene sky = open_scene(o);
  EXPECT_FALSE(sky.has_emitters);
  EXPECT_TRUE(sky.has_lights);
  EXPECT_EQ(sky.environment, EnvironmentKind::sky);
  EXPECT_EQ(sky.light_sampling, LightSampling::nee);
  ASSERT_TRUE(sky.environment_notice);
  EXPECT_NE(sky.environment_notice->find("sun and sky"), std::string::npos) << *sky.environment_notice;

  // No emitter and a constant environment: nothing to sample, bsdf it is.
  o.settings.env_kind = EnvironmentKind::constant;
  o.settings.environment = vec3(0.5f);
  const OpenedScene dark = open_scene(o);
  EXPECT_FALSE(dark.has_lights);
  EXPECT_EQ(dark.environment, EnvironmentKind::constant);
  EXPECT_EQ(dark.light_sampling, LightSampling::bsdf);
  EXPECT_FALSE(dark.environment_notice);
}

TEST(OpenScene, TheViewersUseKeepsAForcedBvhQuality) {
  SceneOptions o = options_for(cornell());
  EXPECT_EQ(open_scene(o, SceneUse::headless).prepared->embree->quality(), BvhQuality::high);
  // Small: the interactive choice is high too.
  EXPECT_EQ(open_scene(o, SceneUse::interactive).prepared->embree->quality(), BvhQuality::high);
  o.embree.quality = BvhQuality::low;
  EXPECT_EQ(open_scene(o, SceneUse::interactive).prepared->embree->quality(), BvhQuality::low);
  EXPECT_EQ(open_scene(o, SceneUse::headless).prepared->embree->quality(), BvhQuality::low);
}

// open_scene follows the loader's stages to the end.
TEST(OpenScene, ProgressReachesTheLastStage) {
  LoadProgress progress;
  open_scene(options_for(cornell()), SceneUse::interactive, &progress);
  EXPECT_EQ(progress.stage.load(), LoadProgress::Stage::done);
}

}  // namespace
}  // namespace pv
