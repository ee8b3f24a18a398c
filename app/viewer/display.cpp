#include "display.h"

#include "embedded_shaders.h"

#include <epoxy/gl.h>

#include <algorithm>
#include <stdexcept>
#include <string>

namespace pv {

namespace {

// Throws with the info log if a compile or link step failed, deleting `object`.
void check_step(GLuint object, bool is_program, const std::string& what) {
  GLint ok = 0;
  if (is_program) glGetProgramiv(object, GL_LINK_STATUS, &ok);
  else glGetShaderiv(object, GL_COMPILE_STATUS, &ok);
  if (ok) return;
  char log[2048] = {};
  if (is_program) {
    glGetProgramInfoLog(object, sizeof log, nullptr, log);
    glDeleteProgram(object);
  } else {
    glGetShaderInfoLog(object, sizeof log, nullptr, log);
    glDeleteShader(object);
  }
  throw std::runtime_error("cannot " + what + ": " + log);
}

GLuint compile(GLenum type, const char* source, const char* name) {
  const GLuint s = glCreateShader(type);
  glShaderSource(s, 1, &source, nullptr);
  glCompileShader(s);
  check_step(s, false, std::string("compile ") + name);
  return s;
}

GLuint make_texture() {
  GLuint t = 0;
  glGenTextures(1, &t);
  glBindTexture(GL_TEXTURE_2D, t);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
  return t;
}

void upload_texture(GLuint tex, int w, int h, bool resize, GLint internal, GLenum format, const void* data) {
  glBindTexture(GL_TEXTURE_2D, tex);
  glPixelStorei(GL_UNPACK_ALIGNMENT, 4);
  if (resize) glTexImage2D(GL_TEXTURE_2D, 0, internal, w, h, 0, format, GL_FLOAT, data);
  else glTexSubImage2D(GL_TEXTURE_2D, 0, 0, 0, w, h, format, GL_FLOAT, data);
}

}  // namespace

Display::Display() {
  const GLuint vs = compile(GL_VERTEX_SHADER, shaders::display_vert, "display.vert");
  GLuint fs = 0;
  try {
    fs = compile(GL_FRAGMENT_SHADER, shaders::display_frag, "display.frag");
  } catch (...) {
    glDeleteShader(vs);
    throw;
  }
  program_ = glCreateProgram();
  glAttachShader(program_, vs);
  glAttachShader(program_, fs);
  glLinkProgram(program_);
  glDeleteShader(vs);
  glDeleteShader(fs);
  check_step(program_, true, "link the display shaders");
  glGenVertexArrays(1, &vao_);
  for (SideTextures& s : side_) {
    s.sums = make_texture();
    s.error = make_texture();
  }
}

Display::~Display() {
  for (SideTextures& s : side_) {
    glDeleteTextures(1, &s.sums);
    glDeleteTextures(1, &s.error);
  }
  glDeleteVertexArrays(1, &vao_);
  glDeleteProgram(program_);
}

void Display::upload(const SessionFrame& frame) {
  sides_ = int(std::min<size_t>(frame.sides.size(), 2));
  for (int i = 0; i < sides_; ++i) {
    const SideFrame& in = frame.sides[size_t(i)];
    SideTextures& t = side_[i];
    const bool resize = t.width != in.width || t.height != in.height;
    upload_texture(t.sums, in.width, in.height, resize, GL_RGBA32F, GL_RGBA, in.sums.data());
    upload_texture(t.error, in.width, in.height, resize, GL_R32F, GL_RED, in.pixel_relmse.data());
    t.width = in.width;
    t.height = in.height;
    t.max_weight = in.max_weight;
  }
}

void Display::draw(const ViewportRect& vp, const DisplayOptions& o) const {
  if (sides_ == 0) return;
  glViewport(vp.x, vp.y, vp.width, vp.height);
  glUseProgram(program_);
  // Texture units: 0, 1 sums of sides 0, 1; 2, 3 their error maps.
  for (int i = 0; i < 2; ++i) {
    const SideTextures& t = side_[sides_ > 1 ? i : 0];
    glActiveTexture(GL_TEXTURE0 + i);
    glBindTexture(GL_TEXTURE_2D, t.sums);
    glActiveTexture(GL_TEXTURE2 + i);
    glBindTexture(GL_TEXTURE_2D, t.error);
  }
  const GLint sums_units[2] = {0, 1}, error_units[2] = {2, 3};
  glUniform1iv(glGetUniformLocation(program_, "sums"), 2, sums_units);
  glUniform1iv(glGetUniformLocation(program_, "pixel_relmse"), 2, error_units);
  const float max_weight[2] = {side_[0].max_weight, side_[sides_ > 1 ? 1 : 0].max_weight};
  glUniform1fv(glGetUniformLocation(program_, "max_weight"), 2, max_weight);
  glUniform4f(glGetUniformLocation(program_, "viewport"), float(vp.x), float(vp.y), float(vp.width), float(vp.height));
  glUniform1f(glGetUniformLocation(program_, "split"), sides_ > 1 ? o.split : -1.0f);
  glUniform1f(glGetUniformLocation(program_, "exposure"), o.display.exposure);
  glUniform1i(glGetUniformLocation(program_, "tonemap"), int(o.display.tonemap));
  glUniform1i(glGetUniformLocation(program_, "view_mode"), int(o.view));
  glBindVertexArray(vao_);
  glDrawArrays(GL_TRIANGLES, 0, 3);
  glBindVertexArray(0);
  glActiveTexture(GL_TEXTURE0);
}

std::vector<uint8_t> read_framebuffer(int width, int height) {
  std::vector<uint8_t> bottom_up(size_t(width) * size_t(height) * 3);
  glPixelStorei(GL_PACK_ALIGNMENT, 1);
  glReadBuffer(GL_BACK);
  glReadPixels(0, 0, width, height, GL_RGB, GL_UNSIGNED_BYTE, bottom_up.data());
  std::vector<uint8_t> top_down(bottom_up.size());
  const size_t row = size_t(width) * 3;
  for (int y = 0; y < height; ++y)
    std::copy_n(bottom_up.begin() + ptrdiff_t(size_t(height - 1 - y) * row), row, top_down.begin() + ptrdiff_t(size_t(y) * row));
  return top_down;
}

}  // namespace pv
