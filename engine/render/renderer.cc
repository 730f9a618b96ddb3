#include "engine/render/renderer.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <map>
#include <stdexcept>
#include <string>

#include <GL/gl.h>
#include <GL/glext.h>

namespace tvsim {

Eigen::Matrix4f look_at(const Eigen::Vector3d& eye, const Eigen::Vector3d& target, const Eigen::Vector3d& up_in) {
  Eigen::Vector3d f = target - eye;
  if (f.norm() < 1e-12) f = Eigen::Vector3d(0, 1, 0);
  f.normalize();
  Eigen::Vector3d up = up_in.norm() > 0 ? up_in.normalized() : Eigen::Vector3d(0, 0, 1);
  if (std::abs(f.dot(up)) > 0.999) up = std::abs(f.z()) < 0.9 ? Eigen::Vector3d(0, 0, 1) : Eigen::Vector3d(0, 1, 0);
  const Eigen::Vector3d s = f.cross(up).normalized();
  const Eigen::Vector3d u = s.cross(f);
  Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
  m.block<1, 3>(0, 0) = s.transpose();
  m.block<1, 3>(1, 0) = u.transpose();
  m.block<1, 3>(2, 0) = -f.transpose();
  m(0, 3) = -s.dot(eye);
  m(1, 3) = -u.dot(eye);
  m(2, 3) = f.dot(eye);
  return m.cast<float>();
}

Eigen::Matrix4f perspective(double fovy, double aspect, double n, double f) {
  const double t = 1.0 / std::tan(fovy / 2);
  Eigen::Matrix4d p = Eigen::Matrix4d::Zero();
  p(0, 0) = t / aspect;
  p(1, 1) = t;
  p(2, 2) = (f + n) / (n - f);
  p(2, 3) = 2 * f * n / (n - f);
  p(3, 2) = -1;
  return p.cast<float>();
}

namespace {

Eigen::Matrix4f ortho(float l, float r, float b, float t, float n, float f) {
  Eigen::Matrix4f m = Eigen::Matrix4f::Identity();
  m(0, 0) = 2 / (r - l); m(1, 1) = 2 / (t - b); m(2, 2) = -2 / (f - n);
  m(0, 3) = -(r + l) / (r - l); m(1, 3) = -(t + b) / (t - b); m(2, 3) = -(f + n) / (f - n);
  return m;
}

const char* kMainVs = R"(#version 330 core
layout(location = 0) in vec3 aPos;
layout(location = 1) in vec3 aNormal;
layout(location = 2) in vec4 aColor;
uniform mat4 uModel, uViewProj, uLightVP;
uniform mat3 uNormalMat;
uniform vec4 uColor;
uniform int uVertexColors;
out vec3 vN; out vec3 vW; out vec4 vC; out vec4 vL;
void main() {
  vec4 w = uModel * vec4(aPos, 1.0);
  vW = w.xyz;
  vN = uNormalMat * aNormal;
  vC = uVertexColors == 1 ? aColor : uColor;
  vL = uLightVP * w;
  gl_Position = uViewProj * w;
})";

const char* kMainFs = R"(#version 330 core
in vec3 vN; in vec3 vW; in vec4 vC; in vec4 vL;
uniform vec3 uLightDir, uEye;
uniform int uChecker, uShadows, uLit;
uniform float uTexel;
uniform sampler2DShadow uShadowMap;
out vec4 frag;
float shadow(float ndl) {
  vec3 p = vL.xyz / vL.w * 0.5 + 0.5;
  if (p.x <= 0.0 || p.x >= 1.0 || p.y <= 0.0 || p.y >= 1.0 || p.z >= 1.0) return 1.0;
  float bias = uTexel * (1.5 + 3.0 * sqrt(1.0 - ndl * ndl) / max(ndl, 0.1));
  // Four bilinear comparison taps (each a 2x2 PCF with GL_LINEAR) cover a 3x3 texel area.
  float z = p.z - bias;
  float s = texture(uShadowMap, vec3(p.xy + vec2(-0.5, -0.5) * uTexel, z)) +
            texture(uShadowMap, vec3(p.xy + vec2(0.5, -0.5) * uTexel, z)) +
            texture(uShadowMap, vec3(p.xy + vec2(-0.5, 0.5) * uTexel, z)) +
            texture(uShadowMap, vec3(p.xy + vec2(0.5, 0.5) * uTexel, z));
  return 0.25 * s;
}
void main() {
  vec3 base = vC.rgb;
  if (uLit == 0) { frag = vec4(base, vC.a); return; }
  vec3 n = normalize(vN);
  if (!gl_FrontFacing) n = -n;
  if (uChecker == 1) {
    float c = mod(floor(vW.x) + floor(vW.y), 2.0);
    base *= mix(0.78, 1.0, c);
  }
  float ndl = max(dot(n, uLightDir), 0.0);
  float sh = (uShadows == 1 && ndl > 0.0) ? shadow(ndl) : 1.0;
  vec3 v = normalize(uEye - vW);
  vec3 h = normalize(uLightDir + v);
  float spec = pow(max(dot(n, h), 0.0), 48.0) * 0.3 * sh * step(0.0, ndl);
  vec3 ambient = base * (0.22 + 0.10 * n.z);
  // A weak fill light from the eye keeps faces turned away from the sun readable.
  float fill = 0.2 * max(dot(n, v), 0.0);
  vec3 col = ambient + base * (0.78 * ndl * sh + fill) + vec3(spec);
  frag = vec4(min(col, vec3(1.0)), vC.a);
})";

const char* kDepthVs = R"(#version 330 core
layout(location = 0) in vec3 aPos;
uniform mat4 uMVP;
void main() { gl_Position = uMVP * vec4(aPos, 1.0); })";
const char* kFlatFs = R"(#version 330 core
uniform vec4 uColor;
out vec4 frag;
void main() { frag = uColor; })";

GLuint compile(GLenum type, const char* src) {
  GLuint s = glCreateShader(type);
  glShaderSource(s, 1, &src, nullptr);
  glCompileShader(s);
  GLint ok = 0;
  glGetShaderiv(s, GL_COMPILE_STATUS, &ok);
  if (!ok) {
    char log[2048];
    glGetShaderInfoLog(s, sizeof log, nullptr, log);
    throw std::runtime_error(std::string("GL shader: ") + log);
  }
  return s;
}

GLuint program(const char* vs, const char* fs) {
  GLuint p = glCreateProgram();
  GLuint a = compile(GL_VERTEX_SHADER, vs), b = compile(GL_FRAGMENT_SHADER, fs);
  glAttachShader(p, a);
  glAttachShader(p, b);
  glLinkProgram(p);
  glDeleteShader(a);
  glDeleteShader(b);
  GLint ok = 0;
  glGetProgramiv(p, GL_LINK_STATUS, &ok);
  if (!ok) {
    char log[2048];
    glGetProgramInfoLog(p, sizeof log, nullptr, log);
    throw std::runtime_error(std::string("GL program: ") + log);
  }
  return p;
}

struct GpuMesh {
  GLuint vao = 0, vbo = 0, ibo = 0;
  GLsizei count = 0;
  Eigen::AlignedBox3f bounds;
};

struct Target {
  int w = 0, h = 0, samples = 0;
  GLuint ms_fbo = 0, ms_color = 0, ms_depth = 0;  // multisample (or single when samples = 1)
  GLuint fbo = 0, color = 0, depth = 0;           // resolve and segmentation/depth pass
};

}  // namespace

struct Renderer::Impl {
  GLuint main_prog = 0, flat_prog = 0, depth_prog = 0;
  GLuint shadow_fbo = 0, shadow_tex = 0;
  int shadow_size = 1024;  // [px] the casters' bounding sphere fills it
  std::vector<std::uint8_t> flip_buf;
  GLuint line_vao = 0, line_vbo = 0;
  std::vector<GpuMesh> meshes;
  std::map<std::tuple<int, int, int>, Target> targets;
  std::vector<float> depth_buf;

  GLint loc(GLuint p, const char* name) const { return glGetUniformLocation(p, name); }

  Target& target(int w, int h, int samples) {
    Target& t = targets[{w, h, samples}];
    if (t.fbo) return t;
    t.w = w; t.h = h; t.samples = samples;
    glGenFramebuffers(1, &t.fbo);
    glGenRenderbuffers(1, &t.color);
    glGenRenderbuffers(1, &t.depth);
    glBindRenderbuffer(GL_RENDERBUFFER, t.color);
    glRenderbufferStorage(GL_RENDERBUFFER, GL_RGBA8, w, h);
    glBindRenderbuffer(GL_RENDERBUFFER, t.depth);
    glRenderbufferStorage(GL_RENDERBUFFER, GL_DEPTH_COMPONENT24, w, h);
    glBindFramebuffer(GL_FRAMEBUFFER, t.fbo);
    glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER, t.color);
    glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_RENDERBUFFER, t.depth);
    if (glCheckFramebufferStatus(GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE)
      throw std::runtime_error("GL: incomplete framebuffer " + std::to_string(w) + "x" + std::to_string(h));
    if (samples > 1) {
      glGenFramebuffers(1, &t.ms_fbo);
      glGenRenderbuffers(1, &t.ms_color);
      glGenRenderbuffers(1, &t.ms_depth);
      glBindRenderbuffer(GL_RENDERBUFFER, t.ms_color);
      glRenderbufferStorageMultisample(GL_RENDERBUFFER, samples, GL_RGBA8, w, h);
      glBindRenderbuffer(GL_RENDERBUFFER, t.ms_depth);
      glRenderbufferStorageMultisample(GL_RENDERBUFFER, samples, GL_DEPTH_COMPONENT24, w, h);
      glBindFramebuffer(GL_FRAMEBUFFER, t.ms_fbo);
      glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER, t.ms_color);
      glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_RENDERBUFFER, t.ms_depth);
      if (glCheckFramebufferStatus(GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE)
        throw std::runtime_error("GL: incomplete multisample framebuffer");
    } else {
      t.ms_fbo = t.fbo;
    }
    return t;
  }

  void ensure_shadow_map() {
    if (shadow_fbo) return;
    glGenTextures(1, &shadow_tex);
    glBindTexture(GL_TEXTURE_2D, shadow_tex);
    glTexImage2D(GL_TEXTURE_2D, 0, GL_DEPTH_COMPONENT24, shadow_size, shadow_size, 0, GL_DEPTH_COMPONENT, GL_FLOAT, nullptr);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_LINEAR);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_COMPARE_MODE, GL_COMPARE_REF_TO_TEXTURE);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_COMPARE_FUNC, GL_LEQUAL);
    glGenFramebuffers(1, &shadow_fbo);
    glBindFramebuffer(GL_FRAMEBUFFER, shadow_fbo);
    glFramebufferTexture2D(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_TEXTURE_2D, shadow_tex, 0);
    glDrawBuffer(GL_NONE);
    glReadBuffer(GL_NONE);
    if (glCheckFramebufferStatus(GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE)
      throw std::runtime_error("GL: incomplete shadow framebuffer");
  }

  void draw_lines(const std::vector<DrawLine>& lines, const Eigen::Matrix4f& vp, bool seg) {
    if (lines.empty() || seg) return;
    glUseProgram(flat_prog);
    glUniformMatrix4fv(loc(flat_prog, "uMVP"), 1, GL_FALSE, vp.data());
    glBindVertexArray(line_vao);
    glBindBuffer(GL_ARRAY_BUFFER, line_vbo);
    for (const auto& l : lines) {
      if (l.points.size() < 2) continue;
      glBufferData(GL_ARRAY_BUFFER, GLsizeiptr(l.points.size() * sizeof(Eigen::Vector3f)), l.points.data(), GL_STREAM_DRAW);
      glUniform4fv(loc(flat_prog, "uColor"), 1, l.color.data());
      glLineWidth(l.width);
      glDrawArrays(GL_LINE_STRIP, 0, GLsizei(l.points.size()));
    }
    glBindVertexArray(0);
  }
};

Renderer::Renderer() : impl_(new Impl) {
  impl_->main_prog = program(kMainVs, kMainFs);
  impl_->flat_prog = program(kDepthVs, kFlatFs);
  impl_->depth_prog = program(kDepthVs, kFlatFs);
  glGenVertexArrays(1, &impl_->line_vao);
  glGenBuffers(1, &impl_->line_vbo);
  glBindVertexArray(impl_->line_vao);
  glBindBuffer(GL_ARRAY_BUFFER, impl_->line_vbo);
  glEnableVertexAttribArray(0);
  glVertexAttribPointer(0, 3, GL_FLOAT, GL_FALSE, 3 * sizeof(float), nullptr);
  glBindVertexArray(0);
}

Renderer::~Renderer() {
  for (auto& m : impl_->meshes) {
    glDeleteVertexArrays(1, &m.vao);
    glDeleteBuffers(1, &m.vbo);
    glDeleteBuffers(1, &m.ibo);
  }
  for (auto& [k, t] : impl_->targets) {
    if (t.ms_fbo != t.fbo) {
      glDeleteFramebuffers(1, &t.ms_fbo);
      glDeleteRenderbuffers(1, &t.ms_color);
      glDeleteRenderbuffers(1, &t.ms_depth);
    }
    glDeleteFramebuffers(1, &t.fbo);
    glDeleteRenderbuffers(1, &t.color);
    glDeleteRenderbuffers(1, &t.depth);
  }
  if (impl_->shadow_fbo) {
    glDeleteFramebuffers(1, &impl_->shadow_fbo);
    glDeleteTextures(1, &impl_->shadow_tex);
  }
  glDeleteVertexArrays(1, &impl_->line_vao);
  glDeleteBuffers(1, &impl_->line_vbo);
  glDeleteProgram(impl_->main_prog);
  glDeleteProgram(impl_->flat_prog);
  glDeleteProgram(impl_->depth_prog);
  delete impl_;
}

int Renderer::upload(const TriMesh& m) {
  GpuMesh g;
  g.bounds = m.bounds();
  std::vector<float> v;
  v.reserve(m.positions.size() * 10);
  for (std::size_t i = 0; i < m.positions.size(); ++i) {
    const auto& p = m.positions[i];
    const auto& n = m.normals[i];
    const Eigen::Vector4f c = m.colors.empty() ? Eigen::Vector4f::Ones() : m.colors[i];
    v.insert(v.end(), {p.x(), p.y(), p.z(), n.x(), n.y(), n.z(), c.x(), c.y(), c.z(), c.w()});
  }
  glGenVertexArrays(1, &g.vao);
  glGenBuffers(1, &g.vbo);
  glGenBuffers(1, &g.ibo);
  glBindVertexArray(g.vao);
  glBindBuffer(GL_ARRAY_BUFFER, g.vbo);
  glBufferData(GL_ARRAY_BUFFER, GLsizeiptr(v.size() * sizeof(float)), v.data(), GL_STATIC_DRAW);
  glBindBuffer(GL_ELEMENT_ARRAY_BUFFER, g.ibo);
  glBufferData(GL_ELEMENT_ARRAY_BUFFER, GLsizeiptr(m.indices.size() * sizeof(std::uint32_t)), m.indices.data(), GL_STATIC_DRAW);
  const GLsizei stride = 10 * sizeof(float);
  glEnableVertexAttribArray(0);
  glVertexAttribPointer(0, 3, GL_FLOAT, GL_FALSE, stride, nullptr);
  glEnableVertexAttribArray(1);
  glVertexAttribPointer(1, 3, GL_FLOAT, GL_FALSE, stride, reinterpret_cast<void*>(3 * sizeof(float)));
  glEnableVertexAttribArray(2);
  glVertexAttribPointer(2, 4, GL_FLOAT, GL_FALSE, stride, reinterpret_cast<void*>(6 * sizeof(float)));
  glBindVertexArray(0);
  g.count = GLsizei(m.indices.size());
  impl_->meshes.push_back(g);
  return int(impl_->meshes.size()) - 1;
}

Eigen::AlignedBox3f Renderer::mesh_bounds(int id) const { return impl_->meshes.at(std::size_t(id)).bounds; }

namespace {
// One read of the bound framebuffer as RGBA (llvmpipe's fast path: a copy), rows reordered
// top first (GL's rows start at the bottom) and alpha dropped.
void read_rgb(Renderer::Impl& I, int w, int h, std::vector<std::uint8_t>& out) {
  const std::size_t n = std::size_t(w) * std::size_t(h);
  I.flip_buf.resize(n * 4);
  out.resize(n * 3);
  glReadPixels(0, 0, w, h, GL_RGBA, GL_UNSIGNED_BYTE, I.flip_buf.data());
  for (int y = 0; y < h; ++y) {
    const std::uint8_t* src = I.flip_buf.data() + std::size_t(h - 1 - y) * std::size_t(w) * 4;
    std::uint8_t* dst = out.data() + std::size_t(y) * std::size_t(w) * 3;
    for (int x = 0; x < w; ++x, src += 4, dst += 3) {
      dst[0] = src[0];
      dst[1] = src[1];
      dst[2] = src[2];
    }
  }
}
}  // namespace

void Renderer::render(const ViewSpec& view, const std::vector<DrawItem>& items, const std::vector<DrawLine>& lines,
                      bool want_depth, bool want_seg, FrameImages& out) {
  Impl& I = *impl_;
  const int w = view.width, h = view.height;
  // Bounds of everything drawn except ground planes: near/far planes and the shadow box.
  Eigen::AlignedBox3f casters;
  float far_d = 1.0f;
  const Eigen::Vector3f eye = view.eye.cast<float>();
  for (const auto& it : items) {
    const auto& b = I.meshes.at(std::size_t(it.mesh)).bounds;
    const Eigen::Vector3f c = (it.model * b.center().homogeneous()).head<3>();
    const float r = b.diagonal().norm() / 2 * it.model.block<3, 3>(0, 0).colwise().norm().maxCoeff();
    far_d = std::max(far_d, (c - eye).norm() + r);
    if (!it.checker && it.casts_shadow) {
      casters.extend(c - Eigen::Vector3f::Constant(r));
      casters.extend(c + Eigen::Vector3f::Constant(r));
    }
  }
  for (const auto& l : lines)
    for (const auto& p : l.points) far_d = std::max(far_d, (p - eye).norm());
  far_d *= 1.05f;
  const float near_d = std::max(1e-3f, far_d * 2e-5f);
  const Eigen::Matrix4f V = look_at(view.eye, view.target, view.up);
  const Eigen::Matrix4f P = perspective(view.fovy, double(w) / double(h), near_d, far_d);
  const Eigen::Matrix4f VP = P * V;
  const Eigen::Vector3f light_dir = Eigen::Vector3f(0.35f, 0.25f, 1.0f).normalized();  // towards the light

  glEnable(GL_DEPTH_TEST);
  glDisable(GL_CULL_FACE);
  glDisable(GL_BLEND);

  // ---- shadow map
  Eigen::Matrix4f light_vp = Eigen::Matrix4f::Identity();
  const bool shadows = view.shadows && !casters.isEmpty();
  if (shadows) {
    I.ensure_shadow_map();
    const Eigen::Vector3f c = casters.center();
    const float R = std::max(1e-3f, casters.diagonal().norm() / 2);
    const Eigen::Matrix4f LV = look_at((c + light_dir * 2 * R).cast<double>(), c.cast<double>(), Eigen::Vector3d(0, 0, 1));
    light_vp = ortho(-R, R, -R, R, 0.0f, 4 * R) * LV;
    glBindFramebuffer(GL_FRAMEBUFFER, I.shadow_fbo);
    glViewport(0, 0, I.shadow_size, I.shadow_size);
    glClear(GL_DEPTH_BUFFER_BIT);
    glUseProgram(I.depth_prog);
    const GLint mvp = I.loc(I.depth_prog, "uMVP");
    for (const auto& it : items) {
      if (it.checker || !it.casts_shadow) continue;
      const Eigen::Matrix4f m = light_vp * it.model;
      glUniformMatrix4fv(mvp, 1, GL_FALSE, m.data());
      const auto& g = I.meshes[std::size_t(it.mesh)];
      glBindVertexArray(g.vao);
      glDrawElements(GL_TRIANGLES, g.count, GL_UNSIGNED_INT, nullptr);
    }
  }

  // ---- colour pass (multisampled)
  Target& T = I.target(w, h, std::max(1, view.samples));
  glBindFramebuffer(GL_FRAMEBUFFER, T.ms_fbo);
  glViewport(0, 0, w, h);
  glClearColor(view.background.x(), view.background.y(), view.background.z(), 1.0f);
  glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
  const GLuint mp = I.main_prog;
  glUseProgram(mp);
  glUniformMatrix4fv(I.loc(mp, "uViewProj"), 1, GL_FALSE, VP.data());
  glUniformMatrix4fv(I.loc(mp, "uLightVP"), 1, GL_FALSE, light_vp.data());
  glUniform3fv(I.loc(mp, "uLightDir"), 1, light_dir.data());
  glUniform3fv(I.loc(mp, "uEye"), 1, eye.data());
  glUniform1i(I.loc(mp, "uShadows"), shadows ? 1 : 0);
  glUniform1f(I.loc(mp, "uTexel"), 1.0f / float(I.shadow_size));
  glUniform1i(I.loc(mp, "uShadowMap"), 0);
  glActiveTexture(GL_TEXTURE0);
  glBindTexture(GL_TEXTURE_2D, shadows ? I.shadow_tex : 0);
  const GLint u_model = I.loc(mp, "uModel"), u_nm = I.loc(mp, "uNormalMat"), u_color = I.loc(mp, "uColor"),
              u_vc = I.loc(mp, "uVertexColors"), u_check = I.loc(mp, "uChecker"), u_lit = I.loc(mp, "uLit");
  // Opaque items first; then translucent ones (a colour with alpha < 1, e.g. a bus that
  // shows the tanks inside) blended over them without writing depth, so what is behind
  // or inside a translucent shell stays visible.
  auto translucent = [](const auto& it) { return !it.vertex_colors && it.color.w() < 0.999f; };
  for (int pass = 0; pass < 2; ++pass) {
    if (pass == 1) {
      glEnable(GL_BLEND);
      glBlendFunc(GL_SRC_ALPHA, GL_ONE_MINUS_SRC_ALPHA);
      glDepthMask(GL_FALSE);
    }
    for (const auto& it : items) {
      if (translucent(it) != (pass == 1)) continue;
      const Eigen::Matrix3f nm = it.model.block<3, 3>(0, 0).inverse().transpose();
      glUniformMatrix4fv(u_model, 1, GL_FALSE, it.model.data());
      glUniformMatrix3fv(u_nm, 1, GL_FALSE, nm.data());
      glUniform4fv(u_color, 1, it.color.data());
      glUniform1i(u_vc, it.vertex_colors ? 1 : 0);
      glUniform1i(u_check, it.checker ? 1 : 0);
      glUniform1i(u_lit, it.lit ? 1 : 0);
      const auto& g = I.meshes[std::size_t(it.mesh)];
      glBindVertexArray(g.vao);
      glDrawElements(GL_TRIANGLES, g.count, GL_UNSIGNED_INT, nullptr);
    }
  }
  glDepthMask(GL_TRUE);
  glDisable(GL_BLEND);
  I.draw_lines(lines, VP, false);
  if (T.ms_fbo != T.fbo) {
    glBindFramebuffer(GL_READ_FRAMEBUFFER, T.ms_fbo);
    glBindFramebuffer(GL_DRAW_FRAMEBUFFER, T.fbo);
    glBlitFramebuffer(0, 0, w, h, 0, 0, w, h, GL_COLOR_BUFFER_BIT, GL_NEAREST);
  }
  glBindFramebuffer(GL_FRAMEBUFFER, T.fbo);
  glPixelStorei(GL_PACK_ALIGNMENT, 1);
  out.width = w;
  out.height = h;
  out.rgb.resize(std::size_t(w) * std::size_t(h) * 3);
  // GL's rows start at the bottom; read them straight into top-first order.
  read_rgb(I, w, h, out.rgb);
  {
    const std::uint8_t br = std::uint8_t(std::lround(std::clamp(view.background.x(), 0.0f, 1.0f) * 255));
    const std::uint8_t bg = std::uint8_t(std::lround(std::clamp(view.background.y(), 0.0f, 1.0f) * 255));
    const std::uint8_t bb = std::uint8_t(std::lround(std::clamp(view.background.z(), 0.0f, 1.0f) * 255));
    bool all = true;
    const std::uint8_t* p = out.rgb.data();
    for (std::size_t i = 0, n = out.rgb.size(); i < n && all; i += 3)
      all = std::abs(p[i] - br) <= 1 && std::abs(p[i + 1] - bg) <= 1 && std::abs(p[i + 2] - bb) <= 1;
    out.all_background = all;
  }

  // ---- depth and segmentation (single sample: exact colours and depths)
  out.depth_mm.clear();
  out.seg_rgb.clear();
  if (want_depth || want_seg) {
    glBindFramebuffer(GL_FRAMEBUFFER, T.fbo);
    glClearColor(0, 0, 0, 1);
    glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
    glUseProgram(I.flat_prog);
    const GLint mvp = I.loc(I.flat_prog, "uMVP"), col = I.loc(I.flat_prog, "uColor");
    for (const auto& it : items) {
      if (!it.lit) continue;  // overlays are not part of the scene's depth or labels
      const Eigen::Matrix4f m = VP * it.model;
      const Eigen::Vector4f c(it.seg_color.x(), it.seg_color.y(), it.seg_color.z(), 1.0f);
      glUniformMatrix4fv(mvp, 1, GL_FALSE, m.data());
      glUniform4fv(col, 1, c.data());
      const auto& g = I.meshes[std::size_t(it.mesh)];
      glBindVertexArray(g.vao);
      glDrawElements(GL_TRIANGLES, g.count, GL_UNSIGNED_INT, nullptr);
    }
    if (want_seg) {
      read_rgb(I, w, h, out.seg_rgb);
    }
    if (want_depth) {
      I.depth_buf.resize(std::size_t(w) * std::size_t(h));
      glReadPixels(0, 0, w, h, GL_DEPTH_COMPONENT, GL_FLOAT, I.depth_buf.data());
      out.depth_mm.resize(I.depth_buf.size());
      const double n = near_d, f = far_d;
      for (int y = 0; y < h; ++y) {
        for (int x = 0; x < w; ++x) {
          const double d = I.depth_buf[std::size_t(h - 1 - y) * std::size_t(w) + std::size_t(x)];
          std::uint16_t mm = 0;
          if (d < 1.0) {
            const double z = 2 * n * f / (f + n - (2 * d - 1) * (f - n));  // [m] along the view axis
            mm = std::uint16_t(std::clamp(std::lround(z * 1000.0), 1L, 65535L));
          }
          out.depth_mm[std::size_t(y) * std::size_t(w) + std::size_t(x)] = mm;
        }
      }
    }
  }
  glBindFramebuffer(GL_FRAMEBUFFER, 0);
  const GLenum err = glGetError();
  if (err != GL_NO_ERROR) throw std::runtime_error("GL error " + std::to_string(err) + " while rendering");
}

}  // namespace tvsim
