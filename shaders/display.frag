#version 330 core
// Accumulation buffer -> display. Mirrors core/film/tonemap.cpp (exposure, tonemap,
// sRGB) and app/viewer/view_image.cpp (heatmaps, split view) line for line, so
// a screenshot computed on the CPU matches what is shown.
uniform sampler2D sums[2];          // (sum w L, sum w) per side (0: left / only, 1: right)
uniform sampler2D pixel_relmse[2];  // per-pixel relMSE per side (core/film/error_estimate.h)
uniform vec4 viewport;              // x, y (bottom-left, framebuffer pixels), width, height
uniform float split;                // divider x as a fraction of the width; < 0: no split
uniform float exposure;             // stops
uniform int tonemap;                // 0 none, 1 reinhard, 2 aces
uniform int view_mode;              // 0 beauty, 1 error (relMSE), 2 sample weight
uniform float max_weight[2];        // normaliser of the sample-weight view, per side
out vec4 frag_color;

// ACES fitted (Stephen Hill): input matrix, rational curve, output matrix.
vec3 aces_fitted(vec3 c) {
  const mat3 aces_input = transpose(mat3(0.59719, 0.35458, 0.04823,
                                         0.07600, 0.90834, 0.01566,
                                         0.02840, 0.13383, 0.83777));
  const mat3 aces_output = transpose(mat3(1.60475, -0.53108, -0.07367,
                                          -0.10208, 1.10813, -0.00605,
                                          -0.00327, -0.07276, 1.07602));
  c = aces_input * c;
  vec3 a = c * (c + 0.0245786) - 0.000090537;
  vec3 b = c * (0.983729 * c + 0.4329510) + 0.238081;
  c = aces_output * (a / b);
  return clamp(c, vec3(0.0), vec3(1.0));
}

vec3 apply_tonemap(vec3 linear) {
  vec3 c = max(linear, vec3(0.0)) * exp2(exposure);
  if (tonemap == 1) return c / (vec3(1.0) + c);
  if (tonemap == 2) return aces_fitted(c);
  return clamp(c, vec3(0.0), vec3(1.0));
}

float linear_to_srgb(float v) {
  v = clamp(v, 0.0, 1.0);
  return v <= 0.0031308 ? 12.92 * v : 1.055 * pow(v, 1.0 / 2.4) - 0.055;
}

// Heatmap colours: piecewise-linear through five viridis stops, t in [0,1].
vec3 heatmap(float t) {
  const vec3 stops[5] = vec3[5](vec3(0.267, 0.005, 0.329), vec3(0.231, 0.322, 0.545), vec3(0.129, 0.569, 0.549),
                                vec3(0.369, 0.788, 0.384), vec3(0.992, 0.906, 0.145));
  float s = clamp(t, 0.0, 1.0) * 4.0;
  int i = min(int(s), 3);
  return mix(stops[i], stops[i + 1], s - float(i));
}

// Per-pixel relMSE 1e-6 .. 100 (relative error 0.1% .. 1000%) on a log scale.
float relmse_to_unit(float e) { return e > 0.0 ? clamp((log(e) / log(10.0) + 6.0) / 8.0, 0.0, 1.0) : 0.0; }

vec3 srgb(vec3 c) { return vec3(linear_to_srgb(c.r), linear_to_srgb(c.g), linear_to_srgb(c.b)); }

vec3 shade(int side, ivec2 texel) {
  vec4 s = side == 0 ? texelFetch(sums[0], texel, 0) : texelFetch(sums[1], texel, 0);
  if (view_mode == 1) {
    float e = side == 0 ? texelFetch(pixel_relmse[0], texel, 0).r : texelFetch(pixel_relmse[1], texel, 0).r;
    // Black where the error is undefined (a half-buffer has no sample yet).
    return e < 0.0 ? vec3(0.0) : heatmap(relmse_to_unit(e));
  }
  if (view_mode == 2) {
    float m = side == 0 ? max_weight[0] : max_weight[1];
    return vec3(m > 0.0 ? clamp(s.a / m, 0.0, 1.0) : 0.0);
  }
  vec3 mean = s.a > 0.0 ? s.rgb / s.a : vec3(0.0);
  return srgb(apply_tonemap(mean));
}

void main() {
  vec2 uv = (gl_FragCoord.xy - viewport.xy) / viewport.zw;  // 0..1, y up
  int side = (split >= 0.0 && uv.x >= split) ? 1 : 0;
  ivec2 size = side == 0 ? textureSize(sums[0], 0) : textureSize(sums[1], 0);
  // Row 0 of the film is the top of the image.
  ivec2 texel = clamp(ivec2(floor(vec2(uv.x, 1.0 - uv.y) * vec2(size))), ivec2(0), size - 1);
  vec3 c = shade(side, texel);
  frag_color = vec4(floor(c * 255.0 + 0.5) / 255.0, 1.0);
}
