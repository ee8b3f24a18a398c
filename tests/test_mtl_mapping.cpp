// The MTL mapping (material_from_mtl, the table in docs/rendering.md,
// "MTL mapping"): each row yields the right kind and parameters through load_obj on
// a small OBJ + MTL in a temporary folder, and each unsupported combination a
// warning naming FILE.mtl:LINE and the material. Then every edge case renders
// finite and without energy gain in a white furnace.
#include "accuracy_util.h"
#include "load/load_obj.h"
#include "materials/microfacet.h"
#include "test_util.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <sstream>

namespace pv::test {
namespace {

// The names of an MTL text's materials, in order.
std::vector<std::string> material_names(const std::string& mtl) {
  std::vector<std::string> names;
  std::istringstream in(mtl);
  for (std::string line; std::getline(in, line);)
    if (line.rfind("newmtl ", 0) == 0) names.push_back(line.substr(7));
  return names;
}

// A scene loaded from an MTL text.
struct Loaded {
  Scene scene;
  std::string mtl;  // the MTL file's path, as warnings name it
  const Material& operator[](const std::string& name) const {
    for (const Material& m : scene.materials)
      if (m.name == name) return m;
    throw std::runtime_error("no material " + name);
  }
  // The warnings about material `name`.
  std::vector<std::string> warnings_for(const std::string& name) const {
    std::vector<std::string> out;
    for (const std::string& w : scene.warnings)
      if (w.find("material '" + name + "'") != std::string::npos) out.push_back(w);
    return out;
  }
};
// Loads `mtl` as m.mtl in a fresh folder with an OBJ that gives each of its
// materials one triangle (or, with `sphere`, the first one an icosphere).
Loaded load(const std::string& mtl, bool sphere = false) {
  const TempDir dir;
  const std::string mtl_path = dir.write("m.mtl", mtl);
  std::ostringstream obj;
  obj << "mtllib m.mtl\n";
  if (sphere) {
    std::vector<vec3> p;
    std::vector<uvec3> t;
    std::vector<uint32_t> mats;
    append_icosphere(p, t, mats, vec3(0.0f), 1.0f, 3, 0);
    obj.precision(9);
    for (const vec3& v : p) obj << "v " << v.x << ' ' << v.y << ' ' << v.z << '\n';
    obj << "usemtl " << material_names(mtl).front() << '\n';
    for (const uvec3& f : t) obj << "f " << f.x + 1 << ' ' << f.y + 1 << ' ' << f.z + 1 << '\n';
  } else {
    const std::vector<std::string> names = material_names(mtl);
    for (size_t i = 0; i < names.size(); ++i) {
      obj << "v " << i << " 0 0\nv " << i + 1 << " 0 0\nv " << i << " 1 0\n";
      obj << "usemtl " << names[i] << "\nf " << 3 * i + 1 << ' ' << 3 * i + 2 << ' ' << 3 * i + 3 << '\n';
    }
  }
  return {load_obj(dir.write("m.obj", obj.str())), mtl_path};
}

float phong_alpha(float ns) { return std::sqrt(2.0f / (ns + 2.0f)); }

void expect_vec(const vec3& got, const vec3& want, const std::string& what) {
  EXPECT_NEAR(got.x, want.x, 1e-6f) << what;
  EXPECT_NEAR(got.y, want.y, 1e-6f) << what;
  EXPECT_NEAR(got.z, want.z, 1e-6f) << what;
}

// ---- the table's rows -----------------------------------------------------------------

TEST(MtlMapping, PbrMetallicRoughness) {
  const Loaded l = load(
      "newmtl metal\nKd 0.9 0.6 0.3\nPm 1\nPr 0.5\n"
      "newmtl half\nKd 0.8 0.4 0.2\nPm 0.5\nPr 0.4\n"
      "newmtl dielectric\nKd 0.8 0.4 0.2\nPm 0\nPr 0\n"
      "newmtl rough_only\nKd 0.5 0.5 0.5\nPr 1\n"
      "newmtl wins_over_illum\nKd 0.9 0.9 0.9\nillum 4\nNi 1.5\nPm 1\nPr 0.1\n");
  EXPECT_TRUE(l.scene.warnings.empty()) << l.scene.warnings.front();
  const Material& metal = l["metal"];
  EXPECT_EQ(metal.kind, MaterialKind::conductor);
  expect_vec(metal.ks, vec3(0.9f, 0.6f, 0.3f), "Pm 1: conductor of reflectance Kd");
  EXPECT_FLOAT_EQ(metal.alpha, 0.25f);  // Pr^2
  const Material& half = l["half"];
  EXPECT_EQ(half.kind, MaterialKind::plastic);
  expect_vec(half.kd, vec3(0.4f, 0.2f, 0.1f), "kd = Kd (1 - Pm)");
  expect_vec(half.ks, vec3(0.42f, 0.22f, 0.12f), "ks = mix(0.04, Kd, Pm)");
  EXPECT_FLOAT_EQ(half.alpha, 0.16f);
  const Material& dielectric = l["dielectric"];
  EXPECT_EQ(dielectric.kind, MaterialKind::plastic);
  expect_vec(dielectric.kd, vec3(0.8f, 0.4f, 0.2f), "Pm 0: the whole base");
  expect_vec(dielectric.ks, vec3(0.04f), "Pm 0: a dielectric's 4%");
  EXPECT_EQ(dielectric.alpha, 0.0f);  // Pr 0: a smooth coat
  const Material& rough = l["rough_only"];  // Pm absent: 0
  EXPECT_EQ(rough.kind, MaterialKind::plastic);
  EXPECT_FLOAT_EQ(rough.alpha, 1.0f);
  EXPECT_EQ(l["wins_over_illum"].kind, MaterialKind::conductor) << "Pr/Pm win over illum";
}

TEST(MtlMapping, GlassByIllumOrTransparencyWithAnIndex) {
  const Loaded l = load(
      "newmtl i4\nKd 0 0 0\nillum 4\n"                          // Ni, Tf, Ns absent: 1.5, no tint, smooth
      "newmtl i6\nillum 6\nNi 1.33\nTf 0.8 0.9 1\nNs 100\n"
      "newmtl i7\nillum 7\nNi 2.4\nNs 1000\n"                   // Ns 1000: smooth
      "newmtl i9\nillum 9\nNi 0.7\nNs 0\n"                      // Ns 0: alpha 1
      "newmtl d_ni\nKd 0.5 0.5 0.5\nKs 0.5 0.5 0.5\nillum 2\nd 0.5\nNi 1.5\n"  // d < 1 with Ni > 1 wins over illum 2
      "newmtl tf_ni\nTf 0.5 0.6 0.7\nNi 1.2\n"
      "newmtl kt_ni\nKt 0.9 0.9 0.9\nNi 1.45\n");
  EXPECT_TRUE(l.scene.warnings.empty()) << l.scene.warnings.front();
  for (const char* name : {"i4", "i6", "i7", "i9", "d_ni", "tf_ni", "kt_ni"})
    EXPECT_EQ(l[name].kind, MaterialKind::dielectric) << name;
  EXPECT_FLOAT_EQ(l["i4"].eta, 1.5f) << "Ni absent: 1.5";
  expect_vec(l["i4"].tint, vec3(1.0f), "Tf absent: no tint");
  EXPECT_EQ(l["i4"].alpha, 0.0f) << "Ns absent: smooth";
  EXPECT_FLOAT_EQ(l["i6"].eta, 1.33f);
  expect_vec(l["i6"].tint, vec3(0.8f, 0.9f, 1.0f), "Tf");
  EXPECT_FLOAT_EQ(l["i6"].alpha, phong_alpha(100.0f));
  EXPECT_FLOAT_EQ(l["i7"].eta, 2.4f);
  EXPECT_EQ(l["i7"].alpha, 0.0f) << "Ns 1000: smooth";
  EXPECT_FLOAT_EQ(l["i9"].eta, 0.7f);
  EXPECT_FLOAT_EQ(l["i9"].alpha, 1.0f) << "Ns 0";
  EXPECT_FLOAT_EQ(l["d_ni"].eta, 1.5f);
  expect_vec(l["tf_ni"].tint, vec3(0.5f, 0.6f, 0.7f), "Tf < 1 with Ni > 1");
  EXPECT_FLOAT_EQ(l["kt_ni"].eta, 1.45f);
  expect_vec(l["kt_ni"].tint, vec3(0.9f), "Kt is Tf");
}

TEST(MtlMapping, MirrorsByIllum) {
  const Loaded l = load(
      "newmtl i3\nKd 0.1 0.1 0.1\nKs 0.9 0.8 0.7\nillum 3\n"   // Ns absent: a perfect mirror
      "newmtl i5\nKs 1 1 1\nillum 5\nNs 1000\n"
      "newmtl i8\nKs 0.5 0.5 0.5\nillum 8\nNs 50\n"
      "newmtl rough\nKs 0.5 0.5 0.5\nillum 3\nNs 0\n");
  EXPECT_TRUE(l.scene.warnings.empty()) << l.scene.warnings.front();
  for (const char* name : {"i3", "i5", "i8", "rough"}) EXPECT_EQ(l[name].kind, MaterialKind::conductor) << name;
  expect_vec(l["i3"].ks, vec3(0.9f, 0.8f, 0.7f), "conductor of reflectance Ks");
  EXPECT_EQ(l["i3"].alpha, 0.0f) << "Ns absent: mirror";
  EXPECT_EQ(l["i5"].alpha, 0.0f) << "Ns 1000: mirror";
  EXPECT_FLOAT_EQ(l["i8"].alpha, phong_alpha(50.0f));
  EXPECT_FLOAT_EQ(l["rough"].alpha, 1.0f) << "Ns 0";
}

TEST(MtlMapping, GlossyPlasticByIllum2OrNone) {
  const Loaded l = load(
      "newmtl i2\nKd 0.6 0.5 0.4\nKs 0.3 0.2 0.1\nillum 2\nNs 200\n"
      "newmtl no_illum\nKd 0.6 0.5 0.4\nKs 0.3 0.3 0.3\nNs 20\n"
      "newmtl no_ns\nKd 0.6 0.5 0.4\nKs 0.3 0.3 0.3\nillum 2\n"
      "newmtl huge_ns\nKd 0.6 0.5 0.4\nKs 0.3 0.3 0.3\nillum 2\nNs 1000000\n");
  EXPECT_TRUE(l.scene.warnings.empty()) << l.scene.warnings.front();
  for (const char* name : {"i2", "no_illum", "no_ns", "huge_ns"})
    EXPECT_EQ(l[name].kind, MaterialKind::plastic) << name;
  expect_vec(l["i2"].kd, vec3(0.6f, 0.5f, 0.4f), "kd");
  expect_vec(l["i2"].ks, vec3(0.3f, 0.2f, 0.1f), "coat Ks");
  EXPECT_FLOAT_EQ(l["i2"].alpha, phong_alpha(200.0f));
  EXPECT_FLOAT_EQ(l["no_illum"].alpha, phong_alpha(20.0f));
  // The plastic row has no mirror case: Ns absent reads as tinyobjloader's 1,
  // and Ns 1e6 is a very narrow but rough coat (alpha 0.0014 > kMinRoughAlpha).
  EXPECT_FLOAT_EQ(l["no_ns"].alpha, phong_alpha(1.0f));
  EXPECT_FLOAT_EQ(l["huge_ns"].alpha, phong_alpha(1e6f));
  EXPECT_FALSE(effectively_smooth(l["huge_ns"].alpha));
}

TEST(MtlMapping, OtherwiseLambert) {
  const Loaded l = load(
      "newmtl plain\nKd 0.7 0.6 0.5\n"
      "newmtl i0\nKd 0.7 0.6 0.5\nillum 0\n"
      "newmtl i1\nKd 0.7 0.6 0.5\nillum 1\n"
      "newmtl i2_no_ks\nKd 0.7 0.6 0.5\nillum 2\nKs 0 0 0\n");
  EXPECT_TRUE(l.scene.warnings.empty()) << l.scene.warnings.front();
  for (const char* name : {"plain", "i0", "i1", "i2_no_ks"}) {
    EXPECT_EQ(l[name].kind, MaterialKind::lambert) << name;
    expect_vec(l[name].kd, vec3(0.7f, 0.6f, 0.5f), name);
  }
}

// ---- what does not map: a warning naming FILE.mtl:LINE and the material ---------------

TEST(MtlMapping, UnsupportedCombinationsWarnWithFileLineAndMaterial) {
  const Loaded l = load(
      "newmtl mirror_without_ks\n"  // 1
      "Kd 0.5 0.5 0.5\n"            // 2
      "illum 3\n"                   // 3
      "newmtl illum10\n"            // 4
      "Kd 0.5 0.5 0.5\n"            // 5
      "illum 10\n"                  // 6
      "newmtl too_bright\n"         // 7
      "Kd 0.5 0.5 0.5\n"            // 8
      "Ks 1.5 0.5 2\n"              // 9
      "illum 2\n"                   // 10
      "newmtl coverage\n"           // 11
      "Kd 0.5 0.5 0.5\n"            // 12
      "d 0.5\n"                     // 13
      "newmtl ks_illum1\n"          // 14
      "Kd 0.5 0.5 0.5\n"            // 15
      "Ks 0.5 0.5 0.5\n"            // 16
      "illum 1\n"                   // 17
      "newmtl index_one\n"          // 18
      "Kd 0.5 0.5 0.5\n"            // 19
      "d 0.5\n"                     // 20
      "Ni 1\n");                    // 21
  const std::string& mtl = l.mtl;
  auto expect_warning = [&](const std::string& name, const std::string& want) {
    const std::vector<std::string> w = l.warnings_for(name);
    ASSERT_EQ(w.size(), 1u) << name;
    EXPECT_EQ(w[0], mtl + want) << name;
  };
  expect_warning("mirror_without_ks",
                 ":3: material 'mirror_without_ks': illum 3 is a mirror but Ks is 0 or absent; rendered as Lambert Kd");
  EXPECT_EQ(l["mirror_without_ks"].kind, MaterialKind::lambert);
  expect_vec(l["mirror_without_ks"].kd, vec3(0.5f), "Lambert Kd");
  expect_warning("illum10", ":6: material 'illum10': illum 10 is not supported; rendered as Lambert Kd");
  EXPECT_EQ(l["illum10"].kind, MaterialKind::lambert);
  expect_warning("too_bright",
                 ":9: material 'too_bright': Ks above 1 would reflect more light than arrives; clamped to 1");
  EXPECT_EQ(l["too_bright"].kind, MaterialKind::plastic);
  expect_vec(l["too_bright"].ks, vec3(1.0f, 0.5f, 1.0f), "Ks clamped per channel");
  // d < 1 on a material that is not glass is its coverage (an alpha cut-out), no warning.
  EXPECT_TRUE(l.warnings_for("coverage").empty());
  EXPECT_EQ(l["coverage"].kind, MaterialKind::lambert);
  EXPECT_FLOAT_EQ(l["coverage"].coverage, 0.5f);
  expect_warning("ks_illum1",  // named at its Ks line
                 ":16: material 'ks_illum1': Ks > 0 with illum 1 (no specular term); rendered as Lambert Kd");
  EXPECT_EQ(l["ks_illum1"].kind, MaterialKind::lambert);
  EXPECT_TRUE(l.warnings_for("index_one").empty()) << "Ni 1 is no glass: d is coverage";
  EXPECT_EQ(l["index_one"].kind, MaterialKind::lambert);
  EXPECT_FLOAT_EQ(l["index_one"].coverage, 0.5f);
}

TEST(MtlMapping, ClampedKsOnAMirrorAndBadIndices) {
  const Loaded l = load(
      "newmtl bright_mirror\nKs 3 3 3\nillum 3\n"
      "newmtl bad_ni\nillum 4\nNi 5000\n"
      "newmtl pbr_range\nKd 0.5 0.5 0.5\nPm 2\nPr -1\n");
  EXPECT_EQ(l["bright_mirror"].kind, MaterialKind::conductor);
  expect_vec(l["bright_mirror"].ks, vec3(1.0f), "Ks 3 clamped to 1");
  EXPECT_EQ(l.warnings_for("bright_mirror").size(), 1u);
  EXPECT_EQ(l["bad_ni"].kind, MaterialKind::dielectric);
  EXPECT_FLOAT_EQ(l["bad_ni"].eta, 1.5f) << "out-of-range Ni reads as 1.5";
  ASSERT_EQ(l.warnings_for("bad_ni").size(), 1u);
  EXPECT_EQ(l.warnings_for("bad_ni")[0], l.mtl + ":6: material 'bad_ni': Ni must be in [0.001, 1000]; using 1.5");
  EXPECT_EQ(l["pbr_range"].kind, MaterialKind::conductor) << "Pm 2 clamped to 1";
  EXPECT_EQ(l["pbr_range"].alpha, 0.0f) << "Pr -1 clamped to 0";
  EXPECT_EQ(l.warnings_for("pbr_range").size(), 1u);
}

// ---- the edge cases render: finite, no energy gained -----------------------------------

// Each loaded material on a sphere in a white furnace (L = 1, unlimited
// bounces with roulette; glass without, 1000 bounces: see
// test_materials_render.cpp): no sample is non-finite and the image mean is
// at most L + k sigma; the lossless ones (mirror, smooth glass, Lambert kd 1)
// are L within k sigma.
TEST(MtlMapping, EdgeCasesRenderFiniteWithoutEnergyGain) {
  struct Case {
    const char* mtl;
    bool lossless;
  };
  const std::vector<Case> cases = {
      {"newmtl ns0_metal\nKs 1 1 1\nillum 3\nNs 0\n", false},
      {"newmtl ns1e6_metal\nKs 1 1 1\nillum 3\nNs 1000000\n", true},
      {"newmtl ns0_plastic\nKd 1 1 1\nKs 1 1 1\nillum 2\nNs 0\n", false},
      {"newmtl ns1e6_plastic\nKd 1 1 1\nKs 0.04 0.04 0.04\nillum 2\nNs 1000000\n", false},
      {"newmtl ks_above_1\nKd 1 1 1\nKs 1.5 1.5 1.5\nillum 2\nNs 50\n", false},
      {"newmtl ks_above_1_mirror\nKs 2 2 2\nillum 3\n", true},
      {"newmtl ns0_glass\nillum 7\nNi 1.5\nNs 0\n", false},
      {"newmtl ns1e6_glass\nillum 7\nNi 1.5\nNs 1000000\n", true},
      {"newmtl matched_glass\nillum 7\nNi 1\nNs 10\n", true},
      {"newmtl ni_tiny\nillum 7\nNi 0.001\n", true},
      {"newmtl ni_10\nillum 7\nNi 10\nNs 100\n", false},
      {"newmtl white\nKd 1 1 1\n", true},
  };
  const CameraSpec camera{vec3(0.0f, 0.0f, 4.0f), vec3(0.0f), vec3(0.0f, 1.0f, 0.0f), 36.0f};
  for (const Case& c : cases) {
    const Loaded l = load(c.mtl, true);
    const Material& m = l.scene.materials.front();
    SCOPED_TRACE(m.name);
    RenderSettings s = small_settings(16, samples(64, 2), 41);
    s.environment = vec3(1.0f);
    s.rr_alpha = 0.25f;
    s.max_bounces = -1;
    if (m.kind == MaterialKind::dielectric) {  // no roulette for glass (whispering-gallery paths)
      s.rr_alpha = 0.0f;
      s.max_bounces = 1000;
    }
    const RenderResult r = render(prepare_scene(l.scene), s, camera);
    EXPECT_EQ(r.stats.nonfinite, 0u);
    const MeanDifference d = mean_difference(r.film, r.film, 0.0f);  // the image mean and its standard error
    EXPECT_LE(d.mean_a, 1.0 + kSigma * d.std_error + 2e-5) << "energy gained";
    if (c.lossless) {
      EXPECT_NEAR(d.mean_a, 1.0, kSigma * d.std_error + 2e-5) << "a lossless material";
    } else {
      EXPECT_GT(d.mean_a, 0.3) << "a lossy material loses part of the light, not all";
    }
  }
}

}  // namespace
}  // namespace pv::test
