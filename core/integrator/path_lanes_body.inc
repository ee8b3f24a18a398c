// The lane passes' bodies (path_lanes.h: hit_lanes, number_lanes,
// leave_lanes), written once and compiled once per instruction set:
// path_lanes.cpp includes this file in a namespace of each level's helpers
// (F, I and M, the float, word and mask types of kWidth lanes; first_lanes,
// load, store, gather_floats, gather_words, put, unit_floats, the compares
// and the arithmetic), with that level's target in force. No includes: the
// includer's come first.

size_t hit_lanes(const HitLanesStep& step, LambertLanes& lanes, uint32_t* slot_k, uint32_t* slot_path,
                 uint32_t* escaped, size_t& n_escaped, uint32_t* emitting, size_t& n_emitting) {
  using L = LambertLanes;
  const Scene& s = step.scene;
  n_escaped = n_emitting = 0;
  if (step.live == 0) return 0;
  // What is gathered, as bases and byte offsets.
  // (vec3 and uvec3 are three packed 32-bit values, as Embree reads them too.)
  static_assert(sizeof(vec3) == 3 * sizeof(float) && sizeof(uvec3) == 3 * sizeof(uint32_t));
  const float* positions = reinterpret_cast<const float*>(s.positions.data());
  const uint32_t* triangles = reinterpret_cast<const uint32_t*>(s.triangles.data());
  const float* normals = reinterpret_cast<const float*>(s.normals.data());
  const float* error_bounds = s.error_bounds.data();
  const uint32_t* material_ids = s.material_ids.data();
  // The materials' kd and whether they emit (1 or 0), by material index: up
  // to a vector's lanes of materials in registers, else gathered.
  const MaterialLanes& materials = s.material_lanes;
  const bool few = materials.size() <= size_t(kWidth);
  const M table = few ? first_lanes(materials.size()) : M(0);
  const F table_kd[3] = {load(table, materials.kd[0].data()), load(table, materials.kd[1].data()),
                         load(table, materials.kd[2].data())};
  const F table_emits = load(table, materials.emits.data());

  const I lane = lane_indices();
  const I one_i = splat(1);
  const F zero = splat(0.0f), one = splat(1.0f);

  size_t n = 0;
  for (size_t k0 = 0; k0 < step.live; k0 += kWidth) {
    const M in = first_lanes(step.live - k0);
    const I k = add(splat(int(k0)), lane);
    const I prim = load(in, step.hits.prim + k0);
    const M hit = differ(in, prim, splat(int(kMissed)));
    if (const M miss = in & M(~hit)) {
      const int c = std::popcount(unsigned(miss));
      put(escaped + n_escaped, miss, c, k);
      n_escaped += size_t(c);
    }
    if (!hit) continue;

    // surface_point: the barycentric blend of the corners, in its order.
    const I p3 = add(add(prim, prim), prim);
    const I p3y = add(p3, one_i), p3z = add(p3y, one_i);
    const F u = load(in, step.hits.u + k0), v = load(in, step.hits.v + k0);
    const F w = sub(sub(one, u), v);
    F p[3];
    {
      I corner[3] = {gather_words(hit, p3, triangles), gather_words(hit, p3y, triangles),
                     gather_words(hit, p3z, triangles)};
      for (I& c : corner) c = add(add(c, c), c);
      for (int axis = 0; axis < 3; ++axis) {
        const I a = splat(axis);
        const F q0 = gather_floats(hit, add(corner[0], a), positions);
        const F q1 = gather_floats(hit, add(corner[1], a), positions);
        const F q2 = gather_floats(hit, add(corner[2], a), positions);
        p[axis] = add(add(mul(w, q0), mul(u, q1)), mul(v, q2));
      }
    }
    const F g[3] = {gather_floats(hit, p3, normals), gather_floats(hit, p3y, normals),
                    gather_floats(hit, p3z, normals)};
    const F err = gather_floats(hit, prim, error_bounds);
    const I material = gather_words(hit, prim, material_ids);
    // kd, and whether the material emits (only where it counts).
    F kd[3];
    for (int axis = 0; axis < 3; ++axis)
      kd[axis] = few ? lookup(table_kd[axis], material) : gather_floats(hit, material, materials.kd[axis].data());
    // wo = -ray.d, and cos_o = dot(ng, wo) as glm sums it.
    F wo[3];
    for (int axis = 0; axis < 3; ++axis) wo[axis] = negate(load(hit, step.paths[PathLanes::dx + axis] + k0));

    if (step.emission_counts) {
      // Mirrors emits_towards: seen from its front, an emitter.
      const F cos_o = add(add(mul(g[0], wo[0]), mul(g[1], wo[1])), mul(g[2], wo[2]));
      const M front = greater(hit, cos_o, zero);
      if (front) {
        const F emitter = few ? lookup(table_emits, material) : gather_floats(front, material, materials.emits.data());
        const M emits = greater(front, emitter, zero);
        if (emits) {
          const int c = std::popcount(unsigned(emits));
          put(emitting + n_emitting, emits, c, k);
          n_emitting += size_t(c);
        }
      }
    }
    // Mirrors LambertVertex::black: kd == 0.
    const M black = equal(hit, kd[0], zero) & equal(hit, kd[1], zero) & equal(hit, kd[2], zero);
    const M shade = hit & M(~black);
    if (!shade) continue;
    const int c = std::popcount(unsigned(shade));
    put(slot_k + n, shade, c, k);
    for (int axis = 0; axis < 3; ++axis) {
      put(lanes[L::Field(L::px + axis)] + n, shade, c, p[axis]);
      put(lanes[L::Field(L::gx + axis)] + n, shade, c, g[axis]);
      put(lanes[L::Field(L::wox + axis)] + n, shade, c, wo[axis]);
      put(lanes[L::Field(L::kdx + axis)] + n, shade, c, kd[axis]);
    }
    put(lanes[L::err] + n, shade, c, err);
    put(slot_path + n, shade, c, load(shade, step.path + k0));
    n += size_t(c);
  }
  return n;
}

void number_lanes(const SobolPairLanes& pairs, size_t n, int bounce, bool light, LambertLanes& lanes) {
  using L = LambertLanes;
  // Mirrors draw_vertex_numbers (the Lambert vertex chooses no lobe): each
  // number's field and its dimension's coordinates, the light's only with
  // light.
  const SampleDimension direction = sample_layout::bsdf_direction(bounce), point = sample_layout::light_point(bounce);
  const std::pair<L::Field, const uint32_t*> wanted[5] = {
      {L::udx, pairs.bits(direction)},
      {L::udy, pairs.bits({direction.group, direction.dim + 1})},
      {L::us, pairs.bits(sample_layout::light_choice(bounce))},
      {L::ulx, pairs.bits(point)},
      {L::uly, pairs.bits({point.group, point.dim + 1})}};
  for (size_t q0 = 0; q0 < n; q0 += kWidth) {
    const M in = first_lanes(n - q0);
    for (int w = 0; w < (light ? 5 : 2); ++w)
      store(in, lanes[wanted[w].first] + q0, unit_floats(load(in, wanted[w].second + q0)));
  }
}

size_t leave_lanes(const LeaveLanesStep& step, PathLanes& paths, uint32_t* path, ShadowLanes& shadow,
                   size_t& n_shadow, ZeroLight* zero, size_t& n_zero) {
  using L = LambertLanes;
  using P = PathLanes;
  using S = ShadowLanes;
  const LambertLanes& lanes = step.lanes;
  n_shadow = n_zero = 0;
  const F zero_f = splat(0.0f), alpha = splat(step.rr_alpha);
  const F keep = splat(1.0f - step.rr_alpha);  // leave's divisor
  size_t next = 0;
  for (size_t q0 = 0; q0 < step.n; q0 += kWidth) {
    const M in = first_lanes(step.n - q0);
    // Every load of the chunk comes before its stores: they go to slots
    // below q0 + kWidth, and the later chunks' paths sit at k >= their slot.
    const I k = load(in, step.slot_k + q0);
    const I i = gather_words(in, k, path);
    F beta[3], origin[3];
    for (int axis = 0; axis < 3; ++axis) {
      beta[axis] = gather_floats(in, k, paths[P::bx + axis]);
      origin[axis] = load(in, lanes[L::ox + axis] + q0);
    }
    if (step.take_light) {
      const M ok = differ(in, load(in, lanes.light_ok() + q0), splat(0));
      if (ok) {
        const int c = std::popcount(unsigned(ok));
        for (int axis = 0; axis < 3; ++axis) {
          put(shadow[S::ox + axis] + n_shadow, ok, c, origin[axis]);
          put(shadow[S::dx + axis] + n_shadow, ok, c, load(ok, lanes[L::sx + axis] + q0));
          put(shadow[S::cx + axis] + n_shadow, ok, c, load(ok, lanes[L::cx + axis] + q0));
          put(shadow[S::bx + axis] + n_shadow, ok, c, beta[axis]);
        }
        put(shadow.path() + n_shadow, ok, c, i);
        n_shadow += size_t(c);
      }
      // Mirrors zero_light_sample_matters (is_finite: x - x is 0 for finite
      // x, NaN for infinities and NaN): those are listed.
      M finite = in;
      for (int axis = 0; axis < 3; ++axis) finite &= equal(in, sub(beta[axis], beta[axis]), zero_f);
      if (const M odd = in & M(~ok) & M(~finite)) {
        alignas(64) uint32_t odd_path[kWidth];
        alignas(64) float odd_beta[3][kWidth];
        store_all(odd_path, i);
        for (int axis = 0; axis < 3; ++axis) store_all(odd_beta[axis], beta[axis]);
        for (unsigned bits = odd; bits; bits &= bits - 1) {
          const int j = std::countr_zero(bits);
          zero[n_zero++] = {odd_path[j], vec3(odd_beta[0][j], odd_beta[1][j], odd_beta[2][j])};
        }
      }
    }
    if (!step.next_rays) continue;
    // Mirrors leave: a direction with a density goes on, unless the roulette
    // stops it (roulette_survives, roulette_beta).
    const F pdf = load(in, lanes[L::pdf] + q0);
    M go = greater(in, pdf, zero_f);
    for (int axis = 0; axis < 3; ++axis) beta[axis] = mul(beta[axis], load(in, lanes[L::kdx + axis] + q0));
    if (step.rr_alpha > 0.0f) {
      const F u = unit_floats(load(go, step.roulette + q0));
      go = not_less(go, u, alpha);  // !(u < alpha)
      for (int axis = 0; axis < 3; ++axis) beta[axis] = div(beta[axis], keep);
    }
    if (!go) continue;
    const int c = std::popcount(unsigned(go));
    for (int axis = 0; axis < 3; ++axis) {
      put(paths[P::ox + axis] + next, go, c, origin[axis]);
      put(paths[P::dx + axis] + next, go, c, load(go, lanes[L::wx + axis] + q0));
      put(paths[P::bx + axis] + next, go, c, beta[axis]);
    }
    put(paths[P::prev_pdf] + next, go, c, pdf);
    put(path + next, go, c, i);
    next += size_t(c);
  }
  return next;
}
