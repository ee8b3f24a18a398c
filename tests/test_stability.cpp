// Numerical stability: the image must not depend on the scene's scale or
// position, on the thread count, or on awkward geometry; spawned rays never
// re-hit their own surface; no sample is ever NaN/Inf; long accumulation keeps
// its mean.
#include "accuracy_util.h"
#include "film/filter.h"
#include "integrator/integrator.h"
#include "base/lane_isa.h"
#include "sampling/rng.h"
#include "test_util.h"

#include <embree3/rtcore.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <bit>

#include <cstring>
#include <random>

namespace pv::test {
namespace {

// ---- determinism -----------------------------------------------------------------

// Same seed, 1, 2 and 8 threads: every stored sum bit-identical (samples are
// seeded by pixel and sample index, each pixel is written by one tile).
TEST(Stability, DeterministicForAnyThreadCount) {
  const auto scene = prepare_scene(cornell_scene());
  std::vector<Film> films;
  for (const int threads : {1, 2, 8}) {
    RenderSettings s = small_settings(40, 8, 42);  // 40 px: partial tiles at the edges
    s.threads = threads;
    const RenderResult r = render(scene, s, cornell_camera());
    EXPECT_EQ(r.stats.nonfinite, 0u);
    films.push_back(r.film);
  }
  for (size_t i = 1; i < films.size(); ++i) {
    int differing = 0;
    for (int y = 0; y < films[0].height(); ++y)
      for (int x = 0; x < films[0].width(); ++x) {
        const FilmPixel &a = films[0].pixel(x, y), &b = films[i].pixel(x, y);
        const bool same = a.count == b.count && std::memcmp(&a.half, &b.half, sizeof a.half) == 0 &&
                          std::memcmp(&a.moments, &b.moments, sizeof a.moments) == 0;
        differing += !same;
      }
    EXPECT_EQ(differing, 0) << "pixels differing between 1 and " << (i == 1 ? 2 : 8) << " threads";
  }
  // And a different seed does change the image (the comparison can fail).
  RenderSettings other = small_settings(40, 8, 43);
  const RenderResult r = render(scene, other, cornell_camera());
  EXPECT_NE(std::memcmp(&r.film.pixel(20, 20).half, &films[0].pixel(20, 20).half, sizeof(KahanSum4) * 2), 0);
}

// ---- scale and translation invariance --------------------------------------------

// The Cornell box scaled by 1e-4 .. 1e4 (with its camera), and moved by 1e5
// along each axis, renders the original image within noise (per-pixel
// Z-tests on 2 x 2 blocks, see test_estimators_agree.cpp): no acne, no leaks,
// no lost light. Radiance does not depend on scale, so neither may the image.
TEST(Stability, CornellScaleAndTranslationInvariance) {
  const Scene original = cornell_scene();
  const CameraSpec camera = cornell_camera();
  const RenderResult reference = render(prepare_scene(original), small_settings(24, 1024, 7), camera);
  EXPECT_EQ(reference.stats.nonfinite, 0u);
  struct Transform {
    float scale;
    vec3 offset;
  };
  const Transform transforms[] = {{1e-4f, vec3(0.0f)},          {1e-2f, vec3(0.0f)},          {1e2f, vec3(0.0f)},
                                  {1e4f, vec3(0.0f)},           {1.0f, vec3(1e5f, 0.0f, 0.0f)}, {1.0f, vec3(0.0f, 1e5f, 0.0f)},
                                  {1.0f, vec3(0.0f, 0.0f, 1e5f)}};
  uint64_t seed = 8;
  for (const Transform& t : transforms) {
    SCOPED_TRACE("scale " + std::to_string(t.scale) + " offset " + std::to_string(t.offset.x) + "," +
                 std::to_string(t.offset.y) + "," + std::to_string(t.offset.z));
    const auto scene = prepare_scene(transform_scene(original, t.scale, t.offset));
    const RenderResult r = render(scene, small_settings(24, 1024, seed++), transform_camera(camera, t.scale, t.offset));
    EXPECT_EQ(r.stats.nonfinite, 0u);
    expect_images_agree(reference.film, r.film, 2);
  }
}

// ---- self-intersection ---------------------------------------------------------

// Random triangles of size 1e-4 .. 1e4 at distances up to 1e5 from the origin,
// in random orientations (pbrt's shapes_test): a ray hits a random point, and
// a ray spawned there in a random direction (either side) must never hit the
// same triangle again; its origin must lie strictly on the side it leaves
// towards. Shadow rays from that point to a point on a second (light)
// triangle are never occluded: with only the two triangles in the scene,
// nothing can block them but the endpoints' own surfaces.
TEST(Stability, SpawnedRaysNeverRehitTheirTriangle) {
  std::mt19937_64 gen(2024);
  std::uniform_real_distribution<float> uni(0.0f, 1.0f);
  auto random_dir = [&] {
    const float z = 2.0f * uni(gen) - 1.0f, phi = 2.0f * kPi * uni(gen);
    const float s = std::sqrt(std::max(0.0f, 1.0f - z * z));
    return vec3(s * std::cos(phi), s * std::sin(phi), z);
  };
  int checked = 0, rehits = 0, wrong_side = 0, occluded = 0, shadow_checked = 0;
  for (int trial = 0; trial < 300; ++trial) {
    const float size = std::pow(10.0f, -4.0f + 8.0f * uni(gen));
    // (One draw per statement: the order of a product's operands is the
    // compiler's, and GCC and clang choose differently.)
    const vec3 center_dir = random_dir();
    const vec3 center = center_dir * std::pow(10.0f, -2.0f + 7.0f * uni(gen));
    // An arbitrary triangle around center; sometimes a sliver.
    std::vector<vec3> pos;
    for (int k = 0; k < 3; ++k) pos.push_back(center + size * random_dir());
    if (trial % 4 == 0) pos[2] = glm::mix(pos[0], pos[1], 0.5f) + 1e-3f * size * random_dir();
    // The light: another triangle near the first, at a similar scale.
    const float light_distance = size * (2.0f + uni(gen));
    const vec3 light_center = center + light_distance * random_dir();
    for (int k = 0; k < 3; ++k) pos.push_back(light_center + size * random_dir());
    Scene scene;
    try {
      scene = make_scene(pos, {{0, 1, 2}, {3, 4, 5}}, {0, 0}, {Material{}});
    } catch (const SceneError&) {
      continue;  // both degenerate
    }
    if (scene.triangles.size() != 2) continue;
    const EmbreeScene embree(scene);
    for (int i = 0; i < 100; ++i) {
      // Hit a random point of triangle 0 from a random direction.
      const vec2 b = sample_uniform_triangle({uni(gen), uni(gen)});
      const uvec3 tri = scene.triangles[0];
      const vec3 target = (1.0f - b.x - b.y) * scene.positions[tri.x] + b.x * scene.positions[tri.y] +
                          b.y * scene.positions[tri.z];
      const float distance = size * (1.0f + 10.0f * uni(gen));
      const vec3 origin = target + distance * random_dir();
      // A tiny triangle far out can round the offset away: no direction then.
      if (!(glm::dot(target - origin, target - origin) > 0.0f)) continue;
      const auto hit = embree.intersect(Ray{origin, glm::normalize(target - origin), kInf});
      if (!hit || hit->prim != 0) continue;
      const SurfacePoint sp = surface_point(scene, *hit);
      const vec3 w = random_dir();
      const Ray spawned = spawn_ray(sp, w);
      ++checked;
      const auto again = embree.intersect(spawned);
      if (again && again->prim == 0) ++rehits;
      // The offset origin is on w's side of the plane (in double precision).
      const double side = glm::dot(dvec3(spawned.o) - dvec3(scene.positions[tri.x]), dvec3(scene.normals[0]));
      if (!(side * double(glm::dot(w, sp.ng)) > 0.0)) ++wrong_side;
      // A shadow ray to a random point on the light triangle.
      const vec2 bl = sample_uniform_triangle({uni(gen), uni(gen)});
      const uvec3 lt = scene.triangles[1];
      const vec3 pl = (1.0f - bl.x - bl.y) * scene.positions[lt.x] + bl.x * scene.positions[lt.y] +
                      bl.y * scene.positions[lt.z];
      const SurfacePoint light_point{pl, scene.normals[1], scene.error_bounds[1]};
      // Where the two surfaces are closer than their error bounds (a tiny
      // triangle far out: its bound can exceed its size), they are not apart
      // in float precision, and an end offset by its bound can land beyond
      // the other surface: no shadow ray is checked there.
      const double apart = 2.0 * double(sp.p_error + light_point.p_error);
      const double light_from_plane =
          std::abs(glm::dot(dvec3(pl) - dvec3(scene.positions[tri.x]), dvec3(scene.normals[0])));
      const double point_from_light_plane =
          std::abs(glm::dot(dvec3(sp.p) - dvec3(scene.positions[lt.x]), dvec3(scene.normals[1])));
      if (!(light_from_plane > apart && point_from_light_plane > apart)) continue;
      ++shadow_checked;
      if (embree.occluded(spawn_ray_to(sp, light_point))) ++occluded;
    }
  }
  EXPECT_GT(checked, 20000);
  EXPECT_EQ(rehits, 0) << "of " << checked;
  EXPECT_EQ(wrong_side, 0) << "of " << checked;
  EXPECT_GT(shadow_checked, 20000);
  EXPECT_EQ(occluded, 0) << "of " << shadow_checked << " shadow rays";
}

// The offset's rounding step must be std::nextafter's exact result, for every
// sign of value and direction, zeros, tiny and huge values.
// A closed cube of six quad faces (two triangles each), [-1, 1]^3; each face
// faces inwards or out: sides do not matter where it is used.
Scene cube_scene() {
  std::vector<vec3> p;
  std::vector<uvec3> t;
  std::vector<uint32_t> m;
  const float a = -1.0f, b = 1.0f;
  append_quad(p, t, m, {a, a, a}, {b, a, a}, {b, b, a}, {a, b, a}, 0);
  append_quad(p, t, m, {a, a, b}, {a, b, b}, {b, b, b}, {b, a, b}, 0);
  append_quad(p, t, m, {a, a, a}, {a, b, a}, {a, b, b}, {a, a, b}, 0);
  append_quad(p, t, m, {b, a, a}, {b, a, b}, {b, b, b}, {b, b, a}, 0);
  append_quad(p, t, m, {a, a, a}, {a, a, b}, {b, a, b}, {b, a, a}, 0);
  append_quad(p, t, m, {a, b, a}, {b, b, a}, {b, b, b}, {a, b, b}, 0);
  return make_scene(p, t, m, {make_lambert(vec3(0.5f))});
}

// Embree runs without its robust (watertight) mode: rays aimed exactly at a
// shared edge may slip through, random rays may not. From random points
// inside closed meshes of 80 to 20480 triangles (and a 12-triangle cube,
// whose edges are axis-aligned), random directions always hit; on the finer
// spheres the fast test lets through rays aimed at edge points that the
// robust one catches, so the experiment would see a leak if there were one.
TEST(Stability, RandomRaysNeverSlipThroughClosedMeshes) {
  std::vector<Scene> meshes;
  for (int subdiv : {1, 3, 5}) {
    std::vector<vec3> p;
    std::vector<uvec3> t;
    std::vector<uint32_t> m;
    append_icosphere(p, t, m, vec3(0.3f, -0.2f, 0.1f), 1.0f, subdiv, 0);
    meshes.push_back(make_scene(p, t, m, {make_lambert(vec3(0.5f))}));
  }
  meshes.push_back(cube_scene());
  const int n = samples(500000, 4);
  for (size_t k = 0; k < meshes.size(); ++k) {
    const Scene& s = meshes[k];
    EXPECT_FALSE(needs_robust_traversal(s));
    const EmbreeScene fast(s, EmbreeOptions{.robust = false, .quality = {}, .quads = {}}),
        robust(s, EmbreeOptions{.robust = true, .quality = {}, .quads = {}});
    const vec3 c = s.bounds.center();
    Rng rng(0, k, 77);
    int escaped = 0;
    for (int i = 0; i < n; ++i) {
      const vec3 o = c + 0.5f * vec3(rng.next_float() - 0.5f, rng.next_float() - 0.5f, rng.next_float() - 0.5f);
      const vec3 d = glm::normalize(vec3(rng.next_float() - 0.5f, rng.next_float() - 0.5f, rng.next_float() - 0.5f));
      escaped += !fast.intersect(Ray{o, d, kInf});
    }
    EXPECT_EQ(escaped, 0) << "mesh " << k << ": random rays slipped through edges";
    // The experiment can see a leak: aimed at edge points from the centre,
    // the fast test lets some through and the robust one fewer.
    int fast_misses = 0, robust_misses = 0;
    for (const uvec3& tri : s.triangles)
      for (int e = 0; e < 3; ++e)
        for (int j = 1; j < 4; ++j) {
          const vec3 q = glm::mix(s.positions[tri[e]], s.positions[tri[(e + 1) % 3]], float(j) / 4.0f);
          const Ray aimed{c, glm::normalize(q - c), kInf};
          fast_misses += !fast.intersect(aimed);
          robust_misses += !robust.intersect(aimed);
        }
    if (k == 1 || k == 2) {  // the finer icospheres (the cube's axis-aligned edges hold even in the fast test)
      EXPECT_GT(fast_misses, robust_misses) << "mesh " << k;
    }
    EXPECT_EQ(robust_misses, 0) << "mesh " << k;
  }
}

// ---- quads (EmbreeOptions::quads) ------------------------------------------------

// A quad face's two triangles pair up whatever their rotation; a lone
// triangle, a pair wound against each other and a pair without a shared
// edge do not. Each quad's halves are its triangles: the point Embree's
// quad parametrisation gives at (u, v) is the point triangle_hit's
// barycentrics give on the triangle it names.
TEST(Quads, PairTrianglesThatShareAnEdge) {
  const std::vector<vec3> p = {{0, 0, 0}, {2, 0, 0}, {2, 1, 0.3f}, {0, 1, 0}, {5, 5, 5}, {6, 5, 5}};
  std::vector<uvec3> t = {{0, 1, 2}, {0, 2, 3},   // a quad face as the loader splits it
                          {1, 2, 0}, {2, 3, 0},   // the same, rotated
                          {2, 3, 1}, {3, 0, 1},   // split along the other diagonal
                          {0, 1, 2}, {0, 3, 2},   // wound against each other
                          {0, 1, 2}, {3, 4, 5},   // no shared edge
                          {0, 1, 3}};             // alone at the end
  const QuadMesh m = pair_triangles(t);
  ASSERT_EQ(m.quads.size(), 3u + 2u + 2u + 1u);
  EXPECT_EQ(count_triangle_pairs(t), 3u);
  EXPECT_EQ(std::count_if(m.triangles.begin(), m.triangles.end(), [](const QuadTriangles& q) { return q.paired; }),
            3);
  for (size_t q = 0; q < m.quads.size(); ++q) {
    const auto& v = m.quads[q];
    const QuadTriangles& qt = m.triangles[q];
    EXPECT_EQ(qt.paired, q < 3) << q;
    if (!qt.paired) {
      EXPECT_EQ(v[3], v[2]) << q;  // a triangle alone: its last vertex repeated
    }
    for (float u : {0.1f, 0.45f, 0.7f, 0.95f})
      for (float w : {0.05f, 0.3f, 0.6f, 0.9f}) {
        if (!qt.paired && u + w > 1.0f) continue;  // only the first half exists
        // Embree's halves (v0, v1, v3) and (v2, v3, v1), u' = 1 - u, v' = 1 - v on the second.
        const vec3 expected = u + w <= 1.0f ? (1.0f - u - w) * p[v[0]] + u * p[v[1]] + w * p[v[3]]
                                            : (u + w - 1.0f) * p[v[2]] + (1.0f - u) * p[v[3]] + (1.0f - w) * p[v[1]];
        const RayHit h = triangle_hit(qt, 1.0f, u, w);
        ASSERT_LT(h.prim, t.size());
        EXPECT_EQ(h.prim, qt.first + (qt.paired && u + w > 1.0f ? 1u : 0u));
        const uvec3 tri = t[h.prim];
        const vec3 got = (1.0f - h.u - h.v) * p[tri.x] + h.u * p[tri.y] + h.v * p[tri.z];
        EXPECT_LT(glm::length(got - expected), 1e-5f) << "quad " << q << " at (" << u << ", " << w << ")";
        EXPECT_GE(h.u, 0.0f);
        EXPECT_GE(h.v, 0.0f);
        EXPECT_LE(h.u + h.v, 1.0f + 1e-6f);
      }
  }
}

// quad_hits, in the lanes of every instruction set this machine runs, gives
// triangle_hit's bits for every hit and kMissed for every miss: quads paired
// and alone, every rotation of either half, (u, v) in both halves and on
// the diagonal u + v = 1, counts that are not a multiple of any vector width.
TEST(Quads, QuadHitsInLanesAreTriangleHitsBits) {
  std::vector<QuadTriangles> quads;
  for (uint8_t r0 = 0; r0 < 3; ++r0)
    for (uint8_t r1 = 0; r1 < 3; ++r1)
      for (bool paired : {false, true}) quads.push_back({uint32_t(2 * quads.size() + 5), {r0, r1}, paired});
  Rng rng(0, 0, 17);
  const size_t n = 1000 + 13;
  std::vector<unsigned> geom(n), prim(n);
  std::vector<float> t(n), u(n), v(n);
  for (size_t k = 0; k < n; ++k) {
    geom[k] = k % 7 == 3 ? RTC_INVALID_GEOMETRY_ID : 0u;
    prim[k] = uint32_t(rng.next_float() * float(quads.size())) % uint32_t(quads.size());
    t[k] = 1.0f + 100.0f * rng.next_float();
    u[k] = rng.next_float();
    v[k] = k % 5 == 0 ? 1.0f - u[k] : rng.next_float();  // some on the diagonal
    if (!quads[prim[k]].paired && u[k] + v[k] > 1.0f) {  // a lone triangle is only the first half
      u[k] = 1.0f - u[k];
      v[k] = 1.0f - v[k];
    }
  }
  int seconds = 0;
  for (LaneIsa isa : runnable_lane_isas()) {
    for (size_t count : {n, size_t(5), size_t(16), size_t(17)}) {
      std::vector<float> ht(count, -1.0f), hu(count, -1.0f), hv(count, -1.0f);
      std::vector<uint32_t> hp(count, 12345u);
      const HitArrays got{ht.data(), hp.data(), hu.data(), hv.data()};
      quad_hits(quads.data(), geom.data(), prim.data(), t.data(), u.data(), v.data(), count, got, isa);
      for (size_t k = 0; k < count; ++k) {
        if (geom[k] == RTC_INVALID_GEOMETRY_ID) {
          EXPECT_FALSE(got.hit(k)) << "isa " << int(isa) << " hit " << k;
          continue;
        }
        const RayHit want = triangle_hit(quads[prim[k]], t[k], u[k], v[k]);
        ASSERT_TRUE(got.hit(k)) << "isa " << int(isa) << " hit " << k;
        seconds += want.prim != quads[prim[k]].first;
        EXPECT_EQ(got.prim[k], want.prim) << "isa " << int(isa) << " hit " << k;
        EXPECT_EQ(std::bit_cast<uint32_t>(got.t[k]), std::bit_cast<uint32_t>(want.t)) << k;
        EXPECT_EQ(std::bit_cast<uint32_t>(got.u[k]), std::bit_cast<uint32_t>(want.u)) << "isa " << int(isa) << " " << k;
        EXPECT_EQ(std::bit_cast<uint32_t>(got.v[k]), std::bit_cast<uint32_t>(want.v)) << "isa " << int(isa) << " " << k;
      }
    }
  }
  EXPECT_GT(seconds, 100);  // the second halves were reached
}

// Embree with quads finds what it finds with triangles: for rays from random
// points inside the Cornell box and a closed cube of quads, in random
// directions (some leave the box by its open side), the same hits and
// misses, at the same point to within the hits' error bounds, each on the
// same triangle unless it lies on the shared edge of a quad's two halves
// (faces of two triangles each here: triangles 2j and 2j + 1), by single
// rays and by packets alike.
TEST(Quads, HitWhatTrianglesHit) {
  std::vector<Scene> scenes;
  scenes.push_back(cornell_scene());
  scenes.push_back(cube_scene());
  const int n = samples(20000, 4);
  for (size_t k = 0; k < scenes.size(); ++k) {
    const Scene& s = scenes[k];
    const EmbreeScene quads(s), triangles(s, EmbreeOptions{.robust = {}, .quality = {}, .quads = false});
    ASSERT_TRUE(quads.quads()) << k;
    ASSERT_FALSE(triangles.quads()) << k;
    const vec3 c = s.bounds.center(), e = s.bounds.diagonal();
    Rng rng(0, k, 91);
    std::vector<Ray> rays;
    for (int i = 0; i < n; ++i) {
      const vec3 o = c + 0.8f * e * vec3(rng.next_float() - 0.5f, rng.next_float() - 0.5f, rng.next_float() - 0.5f);
      const vec3 d = glm::normalize(vec3(rng.next_float() - 0.5f, rng.next_float() - 0.5f, rng.next_float() - 0.5f));
      rays.push_back(Ray{o, d, kInf});
    }
    std::vector<std::optional<RayHit>> packets(rays.size());
    quads.intersect_batch(rays.data(), rays.size(), packets.data(), RayBatchCall::packet16);
    int hits = 0, other_half = 0;
    for (size_t i = 0; i < rays.size(); ++i) {
      const std::optional<RayHit> want = triangles.intersect(rays[i]);
      // The bench's Embree-alone call agrees on whether there is a hit.
      ASSERT_EQ(quads.intersect_only(rays[i]), bool(want)) << "scene " << k << " ray " << i;
      ASSERT_EQ(triangles.intersect_only(rays[i]), bool(want)) << "scene " << k << " ray " << i;
      for (const std::optional<RayHit>& got : {quads.intersect(rays[i]), packets[i]}) {
        ASSERT_EQ(bool(got), bool(want)) << "scene " << k << " ray " << i;
        if (!want) continue;
        ++hits;
        const SurfacePoint a = surface_point(s, *want), b = surface_point(s, *got);
        const float bound = 4.0f * (a.p_error + b.p_error) + 1e-6f * glm::length(e);
        EXPECT_LT(glm::length(a.p - b.p), bound) << "scene " << k << " ray " << i;
        EXPECT_NEAR(got->t, want->t, 1e-5f * (1.0f + want->t)) << "scene " << k << " ray " << i;
        if (got->prim != want->prim) {
          ++other_half;
          // Only across a quad's shared edge: the two triangles of one quad.
          EXPECT_EQ(std::min(got->prim, want->prim) / 2, std::max(got->prim, want->prim) / 2) << k;
        }
      }
    }
    EXPECT_GT(hits, n) << k;  // most rays hit (both calls counted)
    EXPECT_LT(other_half, hits / 1000 + 1) << k;
  }
  // auto: quads when at least half the triangles are in pairs. One quad
  // face and `lone` separate triangles: 2 of 4 in pairs, then 2 of 5.
  for (int lone : {2, 3}) {
    std::vector<vec3> p;
    std::vector<uvec3> t;
    std::vector<uint32_t> m;
    append_quad(p, t, m, {0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}, 0);
    for (int j = 0; j < lone; ++j) {
      const uint32_t b = uint32_t(p.size());
      const vec3 o(2.0f * float(j + 1), 0.0f, 0.0f);
      p.insert(p.end(), {o, o + vec3(1, 0, 0), o + vec3(0, 1, 0)});
      t.push_back({b, b + 1, b + 2});
      m.push_back(0);
    }
    const Scene few = make_scene(p, t, m, {make_lambert(vec3(0.5f))});
    EXPECT_EQ(count_triangle_pairs(few.triangles), 1u);
    EXPECT_EQ(EmbreeScene(few).quads(), lone == 2) << lone;
    EXPECT_TRUE(EmbreeScene(few, EmbreeOptions{.robust = {}, .quality = {}, .quads = true}).quads());
    EXPECT_FALSE(EmbreeScene(few, EmbreeOptions{.robust = {}, .quality = {}, .quads = false}).quads());
  }
}

// Robust mode is chosen per scene: only where a triangle is a few float
// steps across (SpawnedRaysNeverRehitTheirTriangle has such triangles).
TEST(Stability, RobustModeOnlyForTrianglesFewUlpsAcross) {
  const Scene cornell = cornell_scene();
  EXPECT_FALSE(needs_robust_traversal(cornell));
  EXPECT_FALSE(EmbreeScene(cornell).robust());
  EXPECT_FALSE(needs_robust_traversal(transform_scene(cornell, 1e-4f, vec3(0.0f))));
  EXPECT_FALSE(needs_robust_traversal(transform_scene(cornell, 1.0f, vec3(1e5f, 0.0f, 0.0f))));
  const auto tiny_far = [](float size, float distance) {
    const vec3 c(distance, 0.0f, 0.0f);
    return make_scene({c, c + vec3(size, 0, 0), c + vec3(0, size, 0)}, {{0, 1, 2}}, {0}, {make_lambert(vec3(0.5f))});
  };
  EXPECT_TRUE(needs_robust_traversal(tiny_far(0.005f, 2178.0f)));
  EXPECT_TRUE(EmbreeScene(tiny_far(0.005f, 2178.0f)).robust());
  EXPECT_FALSE(needs_robust_traversal(tiny_far(1.0f, 2178.0f)));
}

TEST(Stability, NextFloatAlongMatchesNextafter) {
  const float values[] = {0.0f, -0.0f, 1.0f, -1.0f, 1e-30f, -1e-30f, 278.0f, -559.2f, 3.4e38f, -3.4e38f,
                          std::numeric_limits<float>::min(), -std::numeric_limits<float>::min()};
  for (float v : values)
    for (float dir : {1.0f, -1.0f, 1e-20f, -1e-20f}) {
      const float expected = std::nextafter(v, dir > 0.0f ? kInf : -kInf);
      EXPECT_EQ(std::bit_cast<uint32_t>(next_float_along(v, dir)), std::bit_cast<uint32_t>(expected)) << v << " " << dir;
    }
  for (float v : values) EXPECT_EQ(std::bit_cast<uint32_t>(next_float_along(v, 0.0f)), std::bit_cast<uint32_t>(v));
}

// ---- hard geometry -------------------------------------------------------------

// The measured Cornell data, light coplanar with the ceiling. What must hold: no NaN/Inf, and no energy beyond the well-posed scene (the light
// 0.1 mm lower): no pixel channel significantly brighter (one-sided, Sidak
// level over the 2 x 2 blocks, as in expect_images_agree).
TEST(Stability, CoplanarCornellLightIsFiniteAndBounded) {
  const RenderResult lowered = render(prepare_scene(cornell_scene(false)), small_settings(24, 1024, 21), cornell_camera());
  const RenderResult coplanar = render(prepare_scene(cornell_scene(true)), small_settings(24, 1024, 22), cornell_camera());
  EXPECT_EQ(lowered.stats.nonfinite, 0u);
  EXPECT_EQ(coplanar.stats.nonfinite, 0u);
  const ZTestResult two_sided = z_test_images(lowered.film, coplanar.film, 2 * 0.01, 1.0f, 0.1, 2);
  int brighter = 0;
  for (int y = 0; y < 24; ++y)
    for (int x = 0; x < 24; ++x)
      for (int c = 0; c < 3; ++c) {
        const double d = coplanar.film.mean(x, y)[c] - lowered.film.mean(x, y)[c];
        const double var = coplanar.film.variance_of_mean(x, y)[c] + lowered.film.variance_of_mean(x, y)[c];
        if (var > 0.0 && 0.5 * std::erfc(d / std::sqrt(2.0 * var)) < two_sided.level / 2) ++brighter;
      }
  EXPECT_EQ(brighter, 0) << "pixel channels brighter than the well-posed scene";
}

// Stricter: the coplanar light should render like the lowered one. It does
// not (found by this suite, not fixed): Embree reports either of two
// coincident triangles, so about a third of the light's pixels show the
// ceiling and the image mean drops by ~25%. Fixing it needs a rule for
// coincident surfaces (e.g. make_scene lifting emitters off coplanar
// surfaces they overlap, as the asset does by hand). Run with
// --gtest_also_run_disabled_tests.
TEST(Stability, DISABLED_CoplanarCornellLightMatchesLoweredLight) {
  const RenderResult lowered = render(prepare_scene(cornell_scene(false)), small_settings(24, 1024, 21), cornell_camera());
  const RenderResult coplanar = render(prepare_scene(cornell_scene(true)), small_settings(24, 1024, 22), cornell_camera());
  expect_images_agree(lowered.film, coplanar.film, 2);
}

// Mean and standard error over all pixels of an image whose expected value is
// the same constant everywhere.
void expect_constant_image(const RenderResult& r, const vec3& value) {
  EXPECT_EQ(r.stats.nonfinite, 0u);
  const Deviation d = deviation(r.film, [&](int, int) { return value; });
  EXPECT_LE(std::abs(d.difference), kSigma * d.std_error + 2e-5 * std::abs(d.mean_expected))
      << "mean " << d.mean_value << " expected " << d.mean_expected;
}

// Coincident faces: the furnace sphere duplicated face for face (same
// albedo) is still a convex white-furnace object, rho L exactly; and the
// camera inside a closed sphere (in the same environment) sees black:
// any leak through the tessellation's edges would show.
TEST(Stability, CoincidentFacesAndCameraInsideClosedObject) {
  const vec3 env(0.5f, 1.0f, 2.0f);
  for (const LightSampling mode : kAllLightSampling) {
    std::vector<vec3> positions;
    std::vector<uvec3> triangles;
    std::vector<uint32_t> mats;
    append_icosphere(positions, triangles, mats, vec3(0.0f), 1.0f, 3, 0);
    append_icosphere(positions, triangles, mats, vec3(0.0f), 1.0f, 3, 0);  // coincident copy
    Material m;
    m.kd = vec3(0.7f);
    const auto scene = prepare_scene(make_scene(positions, triangles, mats, {m}));
    RenderSettings s = small_settings(16, 64, 31);
    s.light_sampling = mode;
    s.environment = env;
    s.max_bounces = 8;
    const CameraSpec outside{vec3(0.0f, 0.0f, 4.0f), vec3(0.0f), vec3(0.0f, 1.0f, 0.0f), 12.0f};
    expect_constant_image(render(scene, s, outside), 0.7f * env);
    // Inside: every path stays inside, so exactly black (no roulette noise to hide a leak).
    s.max_bounces = -1;
    const CameraSpec inside{vec3(0.1f, 0.2f, 0.05f), vec3(1.0f, 0.0f, 0.3f), vec3(0.0f, 1.0f, 0.0f), 90.0f};
    const RenderResult in = render(scene, s, inside);
    EXPECT_EQ(in.stats.nonfinite, 0u);
    float max_value = 0.0f;
    for (int y = 0; y < 16; ++y)
      for (int x = 0; x < 16; ++x) max_value = std::max(max_value, max_component(in.film.mean(x, y)));
    EXPECT_EQ(max_value, 0.0f) << "light leaked into a closed sphere (" << to_string(mode) << ")";
  }
}

// Needle triangles: the Lambert plane and its emitter cut into 2000 strips
// each (aspect ratios up to 4e4 and 2000) render the analytic image, like the
// two-triangle version (k-sigma on the image mean, as in test_analytic.cpp).
TEST(Stability, NeedleTrianglesKeepTheAnalyticAnswer) {
  const LambertScene lambert;
  const auto scene = prepare_scene(lambert.build(2000));
  const CameraSpec camera = lambert_camera();
  const std::vector<vec3> expected = lambert.expected_image(camera, 24, 24);
  for (const LightSampling mode : kAllLightSampling) {
    RenderSettings s = small_settings(24, mode != LightSampling::bsdf ? 128 : 512, 41);
    s.light_sampling = mode;
    const RenderResult r = render(scene, s, camera);
    EXPECT_EQ(r.stats.nonfinite, 0u);
    const Deviation d = deviation(r.film, [&](int x, int y) { return expected[size_t(y * 24 + x)]; });
    EXPECT_LE(std::abs(d.difference), kSigma * d.std_error) << to_string(mode) << " mean " << d.mean_value;
    EXPECT_LT(kSigma * d.std_error, 0.05 * d.mean_expected);
  }
}

// Grazing camera rays: the eye in the plane itself and just above it, looking
// along it. No NaN/Inf, and nothing brighter than the analytic maximum of the
// plane's radiance rho E_max / pi (E is largest right under the emitter's
// centre), within k standard errors.
TEST(Stability, GrazingCameraRaysStayBounded) {
  const LambertScene lambert;
  const auto scene = prepare_scene(lambert.build());
  const vec3 bound = float(lambert.irradiance_factor({0, 0, 0}) / M_PI) * lambert.rho * lambert.le;
  for (const float height : {0.0f, 1e-6f, 1e-3f}) {
    const CameraSpec camera{vec3(0.0f, -5.0f, height), vec3(0.0f, 0.0f, height), vec3(0.0f, 0.0f, 1.0f), 10.0f};
    RenderSettings s = small_settings(16, 256, 51);
    const RenderResult r = render(scene, s, camera);
    EXPECT_EQ(r.stats.nonfinite, 0u) << "height " << height;
    for (int y = 0; y < 16; ++y)
      for (int x = 0; x < 16; ++x)
        for (int c = 0; c < 3; ++c)
          EXPECT_LE(r.film.mean(x, y)[c], bound[c] + kSigma * std::sqrt(r.film.variance_of_mean(x, y)[c]))
              << "pixel " << x << "," << y << " height " << height;
  }
}

// Very bright (1e6) and very dim (1e-6) emitters: the same paths (same seed)
// give the unit-emitter image times the scale, to float rounding (1e-5
// relative per pixel), with no NaN/Inf or flushed-to-zero loss.
TEST(Stability, BrightAndDimEmittersScaleExactly) {
  const CameraSpec camera = lambert_camera();
  LambertScene unit;
  const RenderResult reference = render(prepare_scene(unit.build()), small_settings(16, 64, 61), camera);
  for (const float scale : {1e6f, 1e-6f}) {
    LambertScene scaled = unit;
    scaled.le = unit.le * scale;
    const RenderResult r = render(prepare_scene(scaled.build()), small_settings(16, 64, 61), camera);
    EXPECT_EQ(r.stats.nonfinite, 0u);
    int bad = 0;
    for (int y = 0; y < 16; ++y)
      for (int x = 0; x < 16; ++x)
        for (int c = 0; c < 3; ++c) {
          const double want = double(reference.film.mean(x, y)[c]) * scale;
          bad += !(std::abs(r.film.mean(x, y)[c] - want) <= 1e-5 * std::abs(want));
        }
    EXPECT_EQ(bad, 0) << "pixel channels off at emitter scale " << scale;
    EXPECT_GT(reference.film.mean(8, 8).x, 0.0f);
  }
}

// ---- long accumulation ------------------------------------------------------------

// A million samples of a constant radiance, with the Gaussian filter's
// varying weights, keep the exact mean in the film (compensated sums). The
// same sum in plain float drifts far beyond the tolerance, so the test would
// catch an uncompensated film.
TEST(Stability, MillionSamplesKeepTheMean) {
  const vec3 value(0.1f, 0.7f, 3.3f);
  Film film(1, 1);
  float naive_sum_w = 0.0f, naive_sum_wl = 0.0f;
  Rng rng(0, 0, 5);
  constexpr int kSamples = 1000000;
  for (int i = 0; i < kSamples; ++i) {
    const FilterSample fs = sample_filter(FilterType::gaussian, rng.next_2d());
    film.add_sample(0, 0, uint32_t(i), value, fs.weight);
    naive_sum_w += fs.weight;
    naive_sum_wl += fs.weight * value.x;
  }
  constexpr double kTolerance = 1e-5;  // relative; ~80 float ulps
  const vec3 mean = film.mean(0, 0);
  for (int c = 0; c < 3; ++c) EXPECT_NEAR(mean[c], value[c], kTolerance * value[c]) << "channel " << c;
  for (int k = 0; k < 2; ++k) EXPECT_NEAR(film.half_mean(0, 0, k).y, value.y, kTolerance * value.y);
  const vec3 var = film.variance_of_mean(0, 0);
  EXPECT_TRUE(is_finite(var));
  EXPECT_LE(max_component(var), 1e-9f * value.z * value.z);
  EXPECT_EQ(film.pixel(0, 0).count, uint32_t(kSamples));
  // Negative control: naive float accumulation is visibly wrong.
  EXPECT_GT(std::abs(double(naive_sum_wl) / double(naive_sum_w) - value.x), 0.0);
  EXPECT_GT(std::abs(double(naive_sum_w) - double(film.weighted_sum(0, 0).w)), kTolerance * naive_sum_w);
}

}  // namespace
}  // namespace pv::test
