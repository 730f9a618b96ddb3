#include "engine/render/renderer.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <map>
#include <stdexcept>
#include <string>
#include <vector>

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
uniform vec4 uColor, uClip;
uniform int uVertexColors;
out vec3 vN; out vec3 vW; out vec4 vC; out vec4 vL;
void main() {
  vec4 w = uModel * vec4(aPos, 1.0);
  vW = w.xyz;
  vN = uNormalMat * aNormal;
  vC = uVertexColors == 1 ? aColor : uColor;
  vL = uLightVP * w;
  gl_ClipDistance[0] = dot(uClip, w);
  gl_Position = uViewProj * w;
})";

// Fragment shaders are put together from these pieces (kVersion first).
const char* kVersion = "#version 330 core\n";
const char* kEyeFs = "uniform vec3 uEye;\n";
const char* kFineShadowMap = "#define FINE_SHADOW_MAP\n";

// Spheres whose outline's semi-major axis is under this many pixels are drawn at one depth
// per sprite (its nearest point's along the view axis) instead of the ray's: a shader
// that writes no depth lets the rasteriser reject the samples a nearer surface already
// holds before shading them. The depth is off by at most the radius, so only where such a
// sphere meets another surface (cuts into it, or touches it) may the parting line move,
// by no more than the outline's size.
constexpr float kSmallSpherePx = 3.0f;

// How far a sphere's sprite or quad reaches beyond its outline (DrawSpheres): a tenth of a
// pixel (of a texel in the shadow map), for round-off only. Every sample the outline
// covers lies inside the square around it; the fragments in the fringe beyond it would
// only be discarded.
constexpr float kSpherePad = 0.1f;

// tan(1.4): spheres reaching farther off the view axis than 1.4 rad are drawn as quads and
// never culled.
constexpr float kTanFarOffAxis = 5.7978837f;

// The lighting of every lit surface (meshes and spheres).
const char* kShadeFs = R"(
uniform vec3 uLightDir, uSideDir;
uniform int uShadows;
uniform float uTexel, uBias;
uniform sampler2DShadow uShadowMap;
float shadow(vec4 l, float ndl) {
  vec3 p = l.xyz / l.w * 0.5 + 0.5;
  if (p.x <= 0.0 || p.x >= 1.0 || p.y <= 0.0 || p.y >= 1.0 || p.z >= 1.0) return 1.0;
  float bias = uBias * (1.5 + 3.0 * sqrt(1.0 - ndl * ndl) / max(ndl, 0.1));
  float z = p.z - bias;
#ifdef FINE_SHADOW_MAP
  // One bilinear comparison tap (a 2x2 PCF with GL_LINEAR), for spheres where every pixel
  // spans at least two texels (Renderer::render decides per set): texel steps are then
  // under half a pixel, which the four taps' wider filter would not change visibly.
  return texture(uShadowMap, vec3(p.xy, z));
#else
  // Four bilinear comparison taps (each a 2x2 PCF with GL_LINEAR) cover a 3x3 texel area.
  float s = texture(uShadowMap, vec3(p.xy + vec2(-0.5, -0.5) * uTexel, z)) +
            texture(uShadowMap, vec3(p.xy + vec2(0.5, -0.5) * uTexel, z)) +
            texture(uShadowMap, vec3(p.xy + vec2(-0.5, 0.5) * uTexel, z)) +
            texture(uShadowMap, vec3(p.xy + vec2(0.5, 0.5) * uTexel, z));
  return 0.25 * s;
#endif
}
// Colour `base` at world point w with unit normal n; l = the point in the light's clip
// space; `shadowed`: whether the shadow map applies.
vec3 shade(vec3 base, vec3 n, vec3 w, vec4 l, bool shadowed, float glow) {
  float ndl = max(dot(n, uLightDir), 0.0);
  float sh = (uShadows == 1 && ndl > 0.0 && shadowed) ? shadow(l, ndl) : 1.0;
  vec3 v = normalize(uEye - w);
  vec3 h = normalize(uLightDir + v);
  // (n . h)^48 by squaring: ((x^3)^2)^2)^2)^2.
  float x = max(dot(n, h), 0.0);
  x *= x * x;
  x *= x;
  x *= x;
  x *= x;
  x *= x;
  float spec = x * 0.3 * sh * step(0.0, ndl);
  vec3 ambient = base * (0.20 + 0.08 * n.z);
  // A weak fill light from the eye keeps faces turned away from the sun readable, and a
  // side light (from the camera's left, 25 degrees up, unshadowed) lights the faces a
  // side view sees, which the sun from above only grazes.
  float fill = 0.15 * max(dot(n, v), 0.0);
  float side = 0.38 * max(dot(n, uSideDir), 0.0);
  vec3 col = ambient + base * (0.74 * ndl * sh + fill + side + glow) + vec3(spec);
  return min(col, vec3(1.0));
}
)";

const char* kMainFs = R"(
in vec3 vN; in vec3 vW; in vec4 vC; in vec4 vL;
uniform vec3 uCapN;
uniform int uChecker, uLit, uCap;
uniform float uGlow;
out vec4 frag;
void main() {
  vec3 base = vC.rgb;
  if (uLit == 0) { frag = vec4(base, vC.a); return; }
  vec3 n = normalize(vN);
  // The inside of a cut closed surface, seen through the cut, stands for the cut face
  // (lit as that face, unshadowed: the inside lies below the face it stands for).
  bool cut_face = uCap == 1 && dot(n, uEye - vW) < 0.0;
  if (cut_face) n = uCapN;
  else if (!gl_FrontFacing) n = -n;
  if (uChecker == 1) {
    float c = mod(floor(vW.x) + floor(vW.y), 2.0);
    base *= mix(0.78, 1.0, c);
  }
  frag = vec4(shade(base, n, vW, vL, !cut_face, uGlow), vC.a);
})";

// Depth (shadow map) and flat colour (segmentation, lines): model, clip plane.
const char* kFlatVs = R"(#version 330 core
layout(location = 0) in vec3 aPos;
uniform mat4 uModel, uViewProj;
uniform vec4 uClip;
void main() {
  vec4 w = uModel * vec4(aPos, 1.0);
  gl_ClipDistance[0] = dot(uClip, w);
  gl_Position = uViewProj * w;
})";
const char* kFlatFs = R"(
uniform vec4 uColor;
out vec4 frag;
void main() { frag = uColor; })";

// Sphere impostors (renderer.h): a point sprite per sphere (uPoint = 1; attribute 3:
// centre and radius) or, for spheres whose sprite would be dropped (Impl::draw_spheres), a
// quad (an instance, corners (+-1, +-1)). Perspective (uOrtho = 0): the quad is the
// square around the cone of rays from the eye that touch the sphere, in the sphere's
// front tangent plane (normal along eye -> centre), widened by uPad pixels; orthographic
// (the light; uOrtho = 1, rays along uViewDir): the square around the sphere's outline,
// widened by the length uPad, in the plane through its centre (kSphereShadowFs). An eye
// inside a sphere draws nothing of it.
const char* kSphereVs = R"(#version 330 core
layout(location = 0) in vec2 aCorner;
layout(location = 3) in vec4 aSphere;
uniform mat4 uViewProj;
uniform vec3 uEye, uViewDir, uRight, uUp;
uniform int uOrtho, uPoint, uSpriteDepth;
uniform float uPad, uPixel;
uniform vec2 uViewport;
out vec3 vW;
flat out vec4 vS;
flat out float vPx;
// Small spheres (uSpriteDepth = 1; kSmallSphereFs): the outline's centre [px, window],
// its major axis's direction in the image, its semi-axes [px]; the world directions of
// the two axes and from the centre towards the eye.
flat out vec2 vCen, vAxis, vAB;
flat out vec3 vR, vU, vA;
void main() {
  vec3 c = aSphere.xyz;
  float r = aSphere.w;
  vS = aSphere;
  vPx = uOrtho == 1 ? uPixel : uPixel * length(c - uEye);
  if (uPoint == 1) {
    // A point sprite: the square around the outline, centred on it. Orthographic: the
    // outline is the circle of radius r about the centre. Perspective: the cone of half
    // angle a about the direction at angle th from the view axis meets the image plane in
    // an ellipse from tan(th - a) to tan(th + a) along the radial direction, its
    // semi-major axis the larger.
    vW = c;
    if (uOrtho == 1) {
      gl_Position = uViewProj * vec4(c, 1.0);
      gl_PointSize = 2.0 * (r + uPad) / uPixel;
    } else {
      vec3 e = c - uEye;
      float d = length(e);
      float z = dot(e, uViewDir);
      vec3 lat = e - z * uViewDir;
      float t = length(lat) / z, a = asin(min(r / d, 1.0));
      float th = atan(t), t0 = tan(th - a), t1 = tan(th + a);
      vec3 rad = length(lat) > 1e-9 * d ? lat / length(lat) : uRight;
      gl_Position = uViewProj * vec4(uEye + z * (uViewDir + 0.5 * (t0 + t1) * rad), 1.0);
      gl_PointSize = 2.0 * (0.5 * (t1 - t0) / uPixel + uPad);
      if (uSpriteDepth == 1) {
        // The outline, an ellipse: along the radial direction from tan(th - a) to
        // tan(th + a), across it the semi-axis sin a / sqrt(cos^2 th - sin^2 a) (in units
        // of the focal length, 1 / uPixel pixels). The whole sprite at the depth of the
        // sphere's nearest point along the view axis.
        vec4 n = uViewProj * vec4(c - r * uViewDir, 1.0);
        gl_Position.z = clamp(n.z / n.w, -1.0, 1.0) * gl_Position.w;
        vCen = (gl_Position.xy / gl_Position.w * 0.5 + 0.5) * uViewport;
        vAxis = normalize(vec2(dot(rad, uRight), dot(rad, uUp)));
        float sa = r / d, ct = cos(th);
        vAB = vec2(0.5 * (t1 - t0), sa / sqrt(max(ct * ct - sa * sa, 1e-12))) / uPixel;
        vA = -e / d;
        vR = normalize(rad - dot(rad, vA) * vA);
        vec3 across = -vAxis.y * uRight + vAxis.x * uUp;
        vU = normalize(across - dot(across, vA) * vA);
      }
    }
    return;
  }
  vec3 o, u, v;
  float s;
  if (uOrtho == 1) {
    o = c;
    u = uRight;
    v = uUp;
    s = r + uPad;
  } else {
    vec3 e = c - uEye;
    float d = length(e);
    if (!(d > 1.0001 * r)) {
      vW = c;
      gl_Position = vec4(0.0, 0.0, -2.0, 1.0);
      return;
    }
    vec3 a = e / d;
    u = cross(a, uUp);
    if (dot(u, u) < 1e-12) u = cross(a, uRight);
    u = normalize(u);
    v = cross(u, a);
    float p = d - r;  // the front tangent plane's distance from the eye
    s = p * tan(min(asin(r / d) + uPad * uPixel, 1.55));
    o = uEye + a * p;
  }
  vW = o + s * (aCorner.x * u + aCorner.y * v);
  gl_Position = uViewProj * vec4(vW, 1.0);
})";

// The ray through this fragment against the sphere vS. A quad's fragment has its point
// vW; a point sprite's ray is that of the pixel under gl_FragCoord (perspective: from the
// eye; orthographic: from the point of the plane z = 0 of the light's clip space).
const char* kSphereHitFs = R"(
in vec3 vW;
flat in vec4 vS;
flat in float vPx;  // a pixel's size at the sphere's centre [m]
uniform mat4 uViewProj, uInvViewProj;
uniform vec2 uViewport;  // [px]
uniform vec3 uViewDir, uRight, uUp;
uniform int uOrtho, uPoint;
uniform float uPixel;  // a pixel's size: perspective, its angle [rad]; orthographic [m]
// Returns the signed distance of the ray from the sphere's outline [px] (< 0: it hits) and
// in p the point it hits (on a miss, the ray's closest approach: the anti-aliased fringe).
float hit_sphere(out vec3 p) {
  vec3 ro = vW, rd;
  if (uPoint == 1 && uOrtho == 1) {
    vec4 n = uInvViewProj * vec4(gl_FragCoord.xy / uViewport * 2.0 - 1.0, 0.0, 1.0);
    ro = n.xyz / n.w;
    rd = uViewDir;
  } else if (uPoint == 1) {
    vec2 k = (gl_FragCoord.xy - 0.5 * uViewport) * uPixel;
    ro = uEye;
    rd = normalize(uViewDir + k.x * uRight + k.y * uUp);
  } else {
    rd = uOrtho == 1 ? uViewDir : normalize(vW - uEye);
  }
  vec3 oc = ro - vS.xyz;
  vec3 x = cross(oc, rd);
  float q = dot(x, x);  // the ray's squared distance from the centre
  float r = vS.w;
  p = ro + (-dot(oc, rd) - sqrt(max(r * r - q, 0.0))) * rd;
  return (sqrt(q) - r) / vPx;
}
void set_depth(vec3 p) {
  vec4 c = uViewProj * vec4(p, 1.0);
  gl_FragDepth = 0.5 + 0.5 * c.z / c.w;
}
)";

// Shaded spheres. The samples of the pixel (uSamplePos, the target's sample positions in
// the pixel) that lie inside the outline make the sample mask, as the rasteriser's
// coverage does for a mesh: the distance from the outline at each sample is that at the
// centre plus its screen gradient times the sample's offset. One sample at the centre for
// a single-sampled target.
const char* kSampleShading = "#extension GL_ARB_sample_shading : require\n";
// What both sphere programs (kSphereFs, kSmallSphereFs) take and write.
const char* kSphereOutputsFs = R"(
uniform mat4 uLightVP;
uniform vec4 uColor;
uniform int uSamples;
uniform vec2 uSamplePos[4];
out vec4 frag;
)";
const char* kSphereFs = R"(
void main() {
  vec3 p;
  float e = hit_sphere(p);
  vec2 g = vec2(dFdx(e), dFdy(e));
  int mask = 0;
  for (int i = 0; i < uSamples; ++i)
    if (e + dot(g, uSamplePos[i] - vec2(0.5)) < 0.0) mask |= 1 << i;
  if (mask == 0) discard;
  gl_SampleMask[0] = mask;
  set_depth(p);
  vec3 col = shade(uColor.rgb, normalize(p - vS.xyz), p, uLightVP * vec4(p, 1.0), true, 0.0);
  frag = vec4(col, uColor.a);
})";

// Small spheres (kSmallSpherePx), from the point sprite's coordinates instead of a ray:
// the samples inside the outline's ellipse make the sample mask (exactly: the ellipse's
// coordinates are linear in the image), the normal is that of the orthographic view of
// the sphere at the pixel centre's ellipse coordinates (s, t): s and t along the axes'
// world directions, sqrt(1 - s^2 - t^2) towards the eye. Writes no depth (the sprite's,
// kSphereVs), so the depth test can come first.
const char* kSmallSphereFs = R"(
flat in vec4 vS;
flat in vec2 vCen, vAxis, vAB;
flat in vec3 vR, vU, vA;
void main() {
  vec2 across = vec2(-vAxis.y, vAxis.x);
  vec2 ds = vAxis / vAB.x, dt = across / vAB.y;  // (s, t) per pixel along x and y
  vec2 d = gl_FragCoord.xy - vCen;
  vec2 st = vec2(dot(d, ds), dot(d, dt));
  int mask = 0;
  for (int i = 0; i < uSamples; ++i) {
    vec2 o = uSamplePos[i] - vec2(0.5);
    vec2 q = st + vec2(dot(ds, o), dot(dt, o));
    if (dot(q, q) < 1.0) mask |= 1 << i;
  }
  if (mask == 0) discard;
  gl_SampleMask[0] = mask;
  float k = dot(st, st);
  if (k > 1.0) {  // an edge pixel whose centre is outside: shaded at the outline
    st *= inversesqrt(k);
    k = 1.0;
  }
  vec3 n = normalize(st.x * vR + st.y * vU + sqrt(1.0 - k) * vA);
  vec3 p = vS.xyz + vS.w * n;
  frag = vec4(shade(uColor.rgb, n, p, uLightVP * vec4(p, 1.0), true, 0.0), uColor.a);
})";

// Spheres in the shadow map: the disc of the outline at the centre's depth. For a
// receiver outside the sphere this is exact: within the outline, a point nearer the light
// than the centre plane and not inside the sphere is nearer than its surface (lit), one
// beyond it is behind the whole sphere (shadowed); the sphere's own lit half lies in front
// of the plane. Without a written depth the depth test comes before the shader, and the
// spheres are drawn nearest the light first, so those hidden under others cost little.
const char* kSphereShadowFs = R"(
out vec4 frag;
void main() {
  vec3 p;
  if (hit_sphere(p) > 0.0) discard;
  frag = vec4(1.0);
})";

// The same for point sprites (draw_spheres): the sprite spans 2 (r + uPad) [m] about the
// centre, so the outline is the disc of radius r / (2 (r + uPad)) about the sprite's
// centre in its coordinates, tested at the texel centres as kSphereShadowFs does.
const char* kSphereShadowPointFs = R"(
flat in vec4 vS;
uniform float uPad;
out vec4 frag;
void main() {
  vec2 q = (gl_PointCoord - vec2(0.5)) * (2.0 * (vS.w + uPad));
  if (dot(q, q) > vS.w * vS.w) discard;
  frag = vec4(1.0);
})";

// Spheres in the segmentation and depth images: cut at the pixel's
// centre, true depth.
const char* kSphereFlatFs = R"(
uniform vec4 uColor;
out vec4 frag;
void main() {
  vec3 p;
  if (hit_sphere(p) > 0.0) discard;
  set_depth(p);
  frag = uColor;
})";

GLuint compile(GLenum type, const std::vector<const char*>& src) {
  GLuint s = glCreateShader(type);
  glShaderSource(s, GLsizei(src.size()), src.data(), nullptr);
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

GLuint program(const char* vs, const std::vector<const char*>& fs) {
  GLuint p = glCreateProgram();
  GLuint a = compile(GL_VERTEX_SHADER, {vs}), b = compile(GL_FRAGMENT_SHADER, fs);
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

// The cullings' grid of w x h cells (index y w + x), all `empty` after reset(). A reset
// refills only the box of the cells written since the last one (touch), not the whole grid.
struct CellGrid {
  std::vector<float> v;
  int w = 0, h = 0;
  float empty = 0;
  int x0 = 0, y0 = 0, x1 = -1, y1 = -1;  // the box written since the last reset (none: x0 > x1)
  void reset(int width, int height, float value) {
    if (width != w || height != h || !(value == empty)) {
      w = width;
      h = height;
      empty = value;
      v.assign(std::size_t(w) * std::size_t(h), empty);
    } else {
      for (int y = y0; y <= y1; ++y)
        std::fill(v.begin() + std::ptrdiff_t(y) * w + x0, v.begin() + std::ptrdiff_t(y) * w + x1 + 1, empty);
    }
    x0 = y0 = 0;
    x1 = y1 = -1;
  }
  // Cells c0 ... c1 (of one row).
  Eigen::Map<Eigen::ArrayXf> row(std::size_t c0, std::size_t c1) {
    return Eigen::Map<Eigen::ArrayXf>(v.data() + c0, Eigen::Index(c1 - c0 + 1));
  }
  // Cells with centres within `radius` of (u, v) may have been written.
  void touch(float u, float v_, float radius) {
    const int ax = std::max(0, int(std::floor(u - radius - 1))), bx = std::min(w - 1, int(std::ceil(u + radius + 1)));
    const int ay = std::max(0, int(std::floor(v_ - radius - 1))), by = std::min(h - 1, int(std::ceil(v_ + radius + 1)));
    if (ax > bx || ay > by) return;
    if (x0 > x1) {
      x0 = ax; x1 = bx; y0 = ay; y1 = by;
    } else {
      x0 = std::min(x0, ax); x1 = std::max(x1, bx); y0 = std::min(y0, ay); y1 = std::max(y1, by);
    }
  }
};

struct Target {
  int w = 0, h = 0, samples = 0;
  std::vector<float> sample_pos;  // x, y in the pixel of each sample of ms_fbo
  GLuint ms_fbo = 0, ms_color = 0, ms_depth = 0;  // multisample (or single when samples = 1)
  GLuint fbo = 0, color = 0, depth = 0;           // resolve and segmentation/depth pass
};

// World bounds of an item (its mesh's box through the model matrix).
Eigen::AlignedBox3f world_box(const Eigen::AlignedBox3f& b, const Eigen::Matrix4f& m) {
  Eigen::AlignedBox3f out;
  if (b.isEmpty()) return out;
  for (int k = 0; k < 8; ++k) {
    const Eigen::Vector3f c = b.corner(Eigen::AlignedBox3f::CornerType(k));
    out.extend((m * c.homogeneous()).head<3>());
  }
  return out;
}

}  // namespace

struct Renderer::Impl {
  GLuint main_prog = 0, flat_prog = 0, sphere_prog = 0, sphere_flat_prog = 0, sphere_shadow_prog = 0;
  GLuint sphere_fine_prog = 0;  // sphere_prog with one shadow tap (fine_map)
  // sphere_prog and sphere_fine_prog for small spheres: the sprite's depth, not the ray's
  // (kSmallSpherePx).
  GLuint sphere_small_prog = 0, sphere_small_fine_prog = 0;
  GLuint sphere_shadow_point_prog = 0;  // sphere_shadow_prog for point sprites
  std::vector<Eigen::Vector4f> sorted_spheres;
  GLuint shadow_fbo = 0, shadow_tex = 0;
  int shadow_size = 2048;  // [px] the light's box: what the camera sees
  std::vector<std::uint8_t> flip_buf;
  GLuint line_vao = 0, line_vbo = 0;
  GLuint quad_vao = 0, quad_vbo = 0, sphere_vbo = 0;  // the impostors' corners, their spheres
  GLuint point_vao = 0, point_vbo = 0;                // spheres as point sprites
  float max_point_size = 0;                           // [px]
  std::vector<Eigen::Vector4f> points, quads, small_points;
  CellGrid occluder;        // cull_hidden: per half-pixel cell, the nearest covering centre [m]
  // cull_hidden: per sample of the target (grid s: sample s of every pixel), the least depth
  // along the view axis of a small sphere's sprite covering it [m].
  CellGrid sample_occluder[4];
  CellGrid light_occluder;  // cull_shadowed: per cell, the highest covering centre along the light [m]
  std::vector<std::pair<float, std::size_t>> order;
  std::vector<Eigen::Vector3f> cam;                   // cull_hidden: the centres in camera space
  std::vector<std::vector<Eigen::Vector4f>> visible;  // cull_hidden's result
  std::vector<float> nearest;                         // per set, the least view depth of a visible sphere [m]
  std::vector<GpuMesh> meshes;
  std::map<std::tuple<int, int, int>, Target> targets;
  std::vector<float> depth_buf;
  ShadowBox shadow_box;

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
      GLint n = 0;
      glGetIntegerv(GL_SAMPLES, &n);
      t.sample_pos.resize(2 * std::size_t(std::clamp(n, 1, 4)));
      for (GLint i = 0; i < std::clamp(n, 1, 4); ++i) glGetMultisamplefv(GL_SAMPLE_POSITION, GLuint(i), &t.sample_pos[2 * std::size_t(i)]);
    } else {
      t.ms_fbo = t.fbo;
      t.sample_pos = {0.5f, 0.5f};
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

  // How draw_spheres draws a sphere a: as a point sprite of `size` [px] (the square
  // around its outline), or as a quad (point = false). The arguments as draw_spheres's;
  // dir and right the view's axes.
  struct Sprite {
    bool point = false;
    float size = 0;
  };
  Sprite sprite(const Eigen::Vector4f& a, const Eigen::Vector3f& eye, const Eigen::Vector3f& dir,
                const Eigen::Vector3f& right, const Eigen::Matrix4f& vp, bool ortho, float pad, float pixel) const {
    const Eigen::Vector3f c = a.head<3>();
    const float r = a.w();
    Eigen::Vector3f centre = c;
    float size = 0;
    bool ok = true;
    if (ortho) {
      size = 2 * (r + pad) / pixel;
    } else {
      const Eigen::Vector3f e = c - eye;
      const float d = e.norm(), z = e.dot(dir);
      const Eigen::Vector3f lat = e - z * dir;
      // As in cull_hidden: t0, t1 = tan(th -+ al); ok when th + al < 1.4.
      float t0 = 0, t1 = 0;
      ok = d > 1.0001f * r && z > 0;
      if (ok) {
        const float tt = lat.norm() / z, ta = r / std::sqrt(d * d - r * r), den = 1 - tt * ta;
        t1 = (tt + ta) / std::max(den, 1e-30f);
        t0 = (tt - ta) / (1 + tt * ta);
        ok = den > 0 && t1 < kTanFarOffAxis;
      }
      if (ok) {
        const Eigen::Vector3f rad = lat.norm() > 1e-9f * d ? Eigen::Vector3f(lat.normalized()) : right;
        centre = eye + z * (dir + 0.5f * (t0 + t1) * rad);
        size = 2 * (0.5f * (t1 - t0) / pixel + pad);
      }
    }
    const Eigen::Vector4f q = vp * centre.homogeneous();
    ok = ok && q.w() > 0 && std::abs(q.x()) < 0.999f * q.w() && std::abs(q.y()) < 0.999f * q.w() &&
         std::abs(q.z()) < q.w() && size < max_point_size;
    return {ok, size};
  }

  // Draws a set of spheres with program `prog` (kSphereVs, whose uViewProj = vp is set):
  // the view's axes are the rows of `view_m` (camera_T_world), `ortho` for the light,
  // (w, h) the viewport [px]; `pad` [px] (a length [m] when orthographic) widens each
  // sphere's square, `pixel` as in the shaders. A sphere is a point sprite (one vertex)
  // when the centre of its square is in view and its size within the points' limit: a
  // point whose centre is out of view is dropped whole, so those spheres are quads.
  // With a `small_prog`, the point sprites whose outline's semi-major axis is under
  // kSmallSpherePx (orthographic: every point sprite) are drawn with it (uSpriteDepth =
  // 1), after the others; its uniforms are set here as prog's are.
  void draw_spheres(GLuint prog, const std::vector<Eigen::Vector4f>& at, const Eigen::Matrix4f& view_m,
                    const Eigen::Matrix4f& vp, bool ortho, const Eigen::Vector3f& eye, int w, int h, float pad,
                    float pixel, GLuint small_prog = 0) {
    if (at.empty()) return;
    const Eigen::Vector3f right = view_m.block<1, 3>(0, 0).transpose(), up = view_m.block<1, 3>(1, 0).transpose(),
                          dir = -view_m.block<1, 3>(2, 0).transpose();
    const Eigen::Matrix4f inv = vp.inverse();
    const Eigen::Vector2f viewport{float(w), float(h)};
    for (const GLuint p : {prog, small_prog}) {
      if (!p) continue;
      glUseProgram(p);
      glUniform3fv(loc(p, "uEye"), 1, eye.data());
      glUniform3fv(loc(p, "uRight"), 1, right.data());
      glUniform3fv(loc(p, "uUp"), 1, up.data());
      glUniform3fv(loc(p, "uViewDir"), 1, dir.data());
      glUniformMatrix4fv(loc(p, "uInvViewProj"), 1, GL_FALSE, inv.data());
      glUniform2fv(loc(p, "uViewport"), 1, viewport.data());
      glUniform1i(loc(p, "uOrtho"), ortho ? 1 : 0);
      glUniform1f(loc(p, "uPad"), pad);
      glUniform1f(loc(p, "uPixel"), pixel);
      glUniform1i(loc(p, "uSpriteDepth"), p == small_prog ? 1 : 0);
    }
    glUseProgram(prog);
    // The same square as kSphereVs: its centre (world) and size [px].
    points.clear();
    quads.clear();
    small_points.clear();
    const bool lod = small_prog != 0;
    for (const auto& a : at) {
      const Sprite k = sprite(a, eye, dir, right, vp, ortho, pad, pixel);
      if (k.point && lod && (ortho || k.size < 2 * (kSmallSpherePx + pad)))
        small_points.push_back(a);
      else
        (k.point ? points : quads).push_back(a);
    }
    glUniform1i(loc(prog, "uPoint"), 1);
    if (!points.empty()) {
      glEnable(GL_PROGRAM_POINT_SIZE);
      glBindVertexArray(point_vao);
      glBindBuffer(GL_ARRAY_BUFFER, point_vbo);
      glBufferData(GL_ARRAY_BUFFER, GLsizeiptr(points.size() * sizeof(Eigen::Vector4f)), points.data(), GL_STREAM_DRAW);
      glDrawArrays(GL_POINTS, 0, GLsizei(points.size()));
      glDisable(GL_PROGRAM_POINT_SIZE);
    }
    glUniform1i(loc(prog, "uPoint"), 0);
    if (!quads.empty()) {
      glBindVertexArray(quad_vao);
      glBindBuffer(GL_ARRAY_BUFFER, sphere_vbo);
      glBufferData(GL_ARRAY_BUFFER, GLsizeiptr(quads.size() * sizeof(Eigen::Vector4f)), quads.data(), GL_STREAM_DRAW);
      glDrawArraysInstanced(GL_TRIANGLE_STRIP, 0, 4, GLsizei(quads.size()));
    }
    if (!small_points.empty()) {
      glUseProgram(small_prog);
      glUniform1i(loc(small_prog, "uPoint"), 1);
      glEnable(GL_PROGRAM_POINT_SIZE);
      glBindVertexArray(point_vao);
      glBindBuffer(GL_ARRAY_BUFFER, point_vbo);
      glBufferData(GL_ARRAY_BUFFER, GLsizeiptr(small_points.size() * sizeof(Eigen::Vector4f)), small_points.data(),
                   GL_STREAM_DRAW);
      glDrawArrays(GL_POINTS, 0, GLsizei(small_points.size()));
      glDisable(GL_PROGRAM_POINT_SIZE);
      glUseProgram(prog);
    }
    glBindVertexArray(0);
  }

  // The cells of a w x h grid (cell (x, y) centred at (x + 0.5, y + 0.5), index y w + x)
  // whose centres lie within `radius` of (u, v), row by row: calls f(first, last) with
  // the indices of a row's first and last such cell until it returns false. Returns
  // whether f held on every row.
  template <class F>
  static bool each_row_in_disc(float u, float v, float radius, int w, int h, F&& f) {
    if (!(radius >= 0)) return true;
    const int y0 = std::max(0, int(std::ceil(v - radius - 0.5f))), y1 = std::min(h - 1, int(std::floor(v + radius - 0.5f)));
    for (int y = y0; y <= y1; ++y) {
      const float dy = float(y) + 0.5f - v, s2 = radius * radius - dy * dy;
      if (s2 < 0) continue;
      const float s = std::sqrt(s2);
      const int x0 = std::max(0, int(std::ceil(u - s - 0.5f))), x1 = std::min(w - 1, int(std::floor(u + s - 0.5f)));
      if (x0 > x1) continue;
      const std::size_t row = std::size_t(y) * std::size_t(w);
      if (!f(row + std::size_t(x0), row + std::size_t(x1))) return false;
    }
    return true;
  }

  // The spheres of each set that opaque spheres nearer the eye do not hide entirely
  // (visible[k] for sets[k]), for the camera V with a pixel angle `pixel` and an
  // image_w x image_h image, on a grid of half-pixel cells. In order of distance from the
  // eye, a sphere (centre at distance D) is hidden when every cell that meets the disc
  // about its outline's centre out to the semi-major axis (which holds the outline) lies
  // wholly inside the outline of a sphere whose centre is nearer than D - r: along any
  // ray through its outline a sphere's surface is no farther than its centre (the ray's
  // closest approach to the centre is), and no point of the hidden sphere is nearer than
  // D - r. A sphere drawn marks the cells wholly inside the disc of radius f sin(a) about
  // its outline's centre (inside the outline: the ellipse's semi-axes are at least that)
  // with its centre's distance. Conservative: what it drops could not show a single
  // sample. Spheres out of view are dropped too.
  //
  // Small spheres (drawn by the colour pass's small program, draw_spheres; VP the view
  // projection, `samples` the n sample positions in the pixel) are drawn at one depth,
  // their nearest point's along the view axis, and cover exactly the samples inside the
  // outline's ellipse: per sample, the least such depth of those drawn so far is kept (for
  // the samples inside the disc of the semi-minor axis about the outline's centre), and a
  // small sphere whose samples within its semi-major axis all hold a lesser depth fails
  // the depth test at every one of them. The half-pixel cells' test holds for them with
  // their least depth along the view axis, z - r, in place of D - r (a sprite point at view
  // depth z - r is at least that far from the eye).
  void cull_hidden(const std::vector<DrawSpheres>& sets, const Eigen::Matrix4f& V, const Eigen::Matrix4f& VP,
                   const Eigen::Vector3f& eye, int image_w, int image_h, float pixel, const std::vector<float>& samples) {
    const Eigen::Vector3f vright = V.block<1, 3>(0, 0).transpose(), vdir = -V.block<1, 3>(2, 0).transpose();
    const int n_samples = std::min(4, int(samples.size() / 2));
    for (int s = 0; s < n_samples; ++s) sample_occluder[s].reset(image_w, image_h, INFINITY);
    // The cells: half pixels.
    const int w = 2 * image_w, h = 2 * image_h;
    const float f = 2.0f / pixel;  // [cells]
    occluder.reset(w, h, INFINITY);
    visible.resize(sets.size());
    nearest.assign(sets.size(), INFINITY);
    for (std::size_t k = 0; k < sets.size(); ++k) {
      const auto& at = sets[k].at;
      auto& out = visible[k];
      out.clear();
      const bool opaque = sets[k].color.w() >= 0.999f;
      order.clear();
      cam.resize(at.size());
      for (std::size_t i = 0; i < at.size(); ++i) {
        cam[i] = (V * at[i].head<3>().homogeneous()).head<3>();
        order.emplace_back(cam[i].norm(), i);
      }
      std::sort(order.begin(), order.end());
      for (const auto& entry : order) {
        const float d = entry.first;  // a plain variable: the cell walks' lambdas capture it
        const Eigen::Vector4f& a = at[entry.second];
        const float r = a.w();
        const Eigen::Vector3f& cv = cam[entry.second];
        const float lat = cv.head<2>().norm(), z = -cv.z();
        // The centre at angle th off the axis, the cone's half angle al: t0, t1 =
        // tan(th -+ al), from tan th = lat / z and tan al = r / sqrt(d^2 - r^2).
        float t0 = 0, t1 = 0;
        bool near_axis = false;  // th + al < 1.4
        if (z - r > 0) {
          const float tt = lat / z, ta = r / std::sqrt(d * d - r * r), den = 1 - tt * ta;
          if (den > 0) {
            t1 = (tt + ta) / den;
            t0 = (tt - ta) / (1 + tt * ta);
            near_axis = t1 < kTanFarOffAxis;
          }
        }
        if (!near_axis) {  // reaching behind the eye, or far off the axis
          out.push_back(a);
          nearest[k] = std::min(nearest[k], z - r > 0 ? z - r : 0.0f);
          continue;
        }
        const float tc = 0.5f * (t0 + t1);
        const Eigen::Vector2f dir = lat > 1e-9f * d ? Eigen::Vector2f(cv.head<2>() / lat) : Eigen::Vector2f(1, 0);
        const float u = 0.5f * float(w) + f * tc * dir.x(), v = 0.5f * float(h) + f * tc * dir.y();
        // Cells a sample of which the outline can cover: their centre within the
        // semi-major axis (and a tenth of a pixel) plus half a cell's diagonal of the
        // outline's centre.
        const float reach = 0.5f * f * (t1 - t0) + 0.2f + 0.71f;
        const Sprite sp = sprite(a, eye, vdir, vright, VP, false, kSpherePad, pixel);
        const bool small = sp.point && sp.size < 2 * (kSmallSpherePx + kSpherePad);
        const float key = z - r;  // a small sphere's depth
        const float behind = small ? key : d - r;
        bool hidden = each_row_in_disc(u, v, reach, w, h, [&](std::size_t c0, std::size_t c1) {
          return occluder.row(c0, c1).maxCoeff() < behind;
        });
        // The outline's semi-axes [px] (the minor one: sin a / sqrt(cos^2 th - sin^2 a) in
        // focal lengths) and centre [px], less and more a hundredth of a pixel and a
        // ten-thousandth of the size for round-off.
        const float major = 0.5f * (t1 - t0) / pixel, sa = r / d, ct = z / d;
        const float minor = sa / std::sqrt(std::max(ct * ct - sa * sa, 1e-12f)) / pixel;
        const float pu = 0.5f * u, pv = 0.5f * v, eps = 0.01f + 1e-4f * major;
        if (small && !hidden && n_samples > 0) {
          hidden = true;
          for (int s = 0; s < n_samples && hidden; ++s) {
            CellGrid& g = sample_occluder[s];
            hidden = each_row_in_disc(pu - samples[2 * s] + 0.5f, pv - samples[2 * s + 1] + 0.5f, major + eps, image_w,
                                      image_h, [&](std::size_t c0, std::size_t c1) { return g.row(c0, c1).maxCoeff() < key; });
          }
        }
        if (hidden) continue;
        out.push_back(a);
        nearest[k] = std::min(nearest[k], z - r);
        if (!opaque) continue;
        if (small && minor > eps) {
          for (int s = 0; s < n_samples; ++s) {
            CellGrid& g = sample_occluder[s];
            const float su = pu - samples[2 * s] + 0.5f, sv = pv - samples[2 * s + 1] + 0.5f;
            each_row_in_disc(su, sv, minor - eps, image_w, image_h, [&](std::size_t c0, std::size_t c1) {
              g.row(c0, c1) = g.row(c0, c1).min(key);
              return true;
            });
            g.touch(su, sv, minor);
          }
        }
        // Cells wholly inside the disc: their centre within its radius less half a
        // cell's diagonal.
        const float in = f * r / d - 0.71f;
        if (in <= 0) continue;
        each_row_in_disc(u, v, in, w, h, [&](std::size_t c0, std::size_t c1) {
          occluder.row(c0, c1) = occluder.row(c0, c1).min(d);
          return true;
        });
        occluder.touch(u, v, in);
      }
    }
  }

  // Leaves out of `at` (sorted nearest the light first) the spheres that would not change
  // the shadow map: each writes the depth of its centre on the texels whose centres lie
  // within its outline (a disc of radius r: kSphereShadowFs), so one whose texels all hold
  // depths nearer the light adds nothing. On the map's texels (light_vp: the light's clip
  // space, `texel` [m]), a sphere drawn marks those whose centres lie within r less a
  // margin of its centre with the centre's height along the light; a sphere is dropped
  // when every texel within r plus the margin is marked nearer than its centre. The
  // margin, a twentieth of a texel, is for round-off: the shader tests the same centres.
  // Texels beyond the map hold nothing to draw.
  void cull_shadowed(std::vector<Eigen::Vector4f>& at, const Eigen::Matrix4f& light_vp, const Eigen::Vector3f& light_dir,
                     float texel) {
    const int n = shadow_size;
    const float cell = texel, margin = 0.05f;
    CellGrid& occluder = light_occluder;
    occluder.reset(n, n, -INFINITY);
    std::size_t kept = 0;
    for (const auto& a : at) {
      const Eigen::Vector4f q = light_vp * a.head<3>().homogeneous();
      const float u = (0.5f * q.x() + 0.5f) * float(n), v = (0.5f * q.y() + 0.5f) * float(n);
      const float key = a.head<3>().dot(light_dir), rc = a.w() / cell;
      const float reach = rc + margin;
      const bool hidden = each_row_in_disc(u, v, reach, n, n, [&](std::size_t c0, std::size_t c1) {
        return occluder.row(c0, c1).minCoeff() > key;
      });
      if (hidden) continue;
      at[kept++] = a;
      const float in = rc - margin;
      if (in <= 0) continue;
      each_row_in_disc(u, v, in, n, n, [&](std::size_t c0, std::size_t c1) {
        occluder.row(c0, c1) = occluder.row(c0, c1).max(key);
        return true;
      });
      occluder.touch(u, v, in);
    }
    at.resize(kept);
  }

  // Clip plane state for one item (a plane that keeps everything when unused).
  void set_clip(GLuint prog, bool clipped, const Eigen::Vector4f& plane) {
    static const Eigen::Vector4f keep(0, 0, 0, 1);
    glUniform4fv(loc(prog, "uClip"), 1, clipped ? plane.data() : keep.data());
  }

  void draw_lines(const std::vector<DrawLine>& lines, const Eigen::Matrix4f& vp, bool seg) {
    if (lines.empty() || seg) return;
    glUseProgram(flat_prog);
    const Eigen::Matrix4f I = Eigen::Matrix4f::Identity();
    glUniformMatrix4fv(loc(flat_prog, "uViewProj"), 1, GL_FALSE, vp.data());
    glUniformMatrix4fv(loc(flat_prog, "uModel"), 1, GL_FALSE, I.data());
    set_clip(flat_prog, false, {});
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

  // The light's orthographic box (see the header): light view LV and ortho bounds.
  bool fit_shadow_box(const ViewSpec& view, const std::vector<DrawItem>& items, const std::vector<DrawSpheres>& spheres,
                      const Eigen::Vector3f& light_dir, float far_d, Eigen::Matrix4f& light_vp, float& texel_world,
                      float& depth_range);
};

Renderer::Renderer() : impl_(new Impl) {
  impl_->main_prog = program(kMainVs, {kVersion, kEyeFs, kShadeFs, kMainFs});
  impl_->flat_prog = program(kFlatVs, {kVersion, kFlatFs});
  impl_->sphere_prog = program(kSphereVs, {kVersion, kSampleShading, kEyeFs, kShadeFs, kSphereHitFs, kSphereOutputsFs, kSphereFs});
  impl_->sphere_fine_prog =
      program(kSphereVs, {kVersion, kSampleShading, kFineShadowMap, kEyeFs, kShadeFs, kSphereHitFs, kSphereOutputsFs, kSphereFs});
  impl_->sphere_small_prog =
      program(kSphereVs, {kVersion, kSampleShading, kEyeFs, kShadeFs, kSphereOutputsFs, kSmallSphereFs});
  impl_->sphere_small_fine_prog = program(
      kSphereVs, {kVersion, kSampleShading, kFineShadowMap, kEyeFs, kShadeFs, kSphereOutputsFs, kSmallSphereFs});
  impl_->sphere_flat_prog = program(kSphereVs, {kVersion, kEyeFs, kSphereHitFs, kSphereFlatFs});
  impl_->sphere_shadow_prog = program(kSphereVs, {kVersion, kEyeFs, kSphereHitFs, kSphereShadowFs});
  impl_->sphere_shadow_point_prog = program(kSphereVs, {kVersion, kSphereShadowPointFs});
  glGenVertexArrays(1, &impl_->line_vao);
  glGenBuffers(1, &impl_->line_vbo);
  glGenVertexArrays(1, &impl_->quad_vao);
  glGenBuffers(1, &impl_->quad_vbo);
  glGenBuffers(1, &impl_->sphere_vbo);
  {
    static const float corners[8] = {-1, -1, 1, -1, -1, 1, 1, 1};  // a triangle strip
    glBindVertexArray(impl_->quad_vao);
    glBindBuffer(GL_ARRAY_BUFFER, impl_->quad_vbo);
    glBufferData(GL_ARRAY_BUFFER, sizeof corners, corners, GL_STATIC_DRAW);
    glEnableVertexAttribArray(0);
    glVertexAttribPointer(0, 2, GL_FLOAT, GL_FALSE, 2 * sizeof(float), nullptr);
    glBindBuffer(GL_ARRAY_BUFFER, impl_->sphere_vbo);
    glEnableVertexAttribArray(3);
    glVertexAttribPointer(3, 4, GL_FLOAT, GL_FALSE, 4 * sizeof(float), nullptr);
    glVertexAttribDivisor(3, 1);
    glGenVertexArrays(1, &impl_->point_vao);
    glGenBuffers(1, &impl_->point_vbo);
    glBindVertexArray(impl_->point_vao);
    glVertexAttrib2f(0, 0, 0);
    glBindBuffer(GL_ARRAY_BUFFER, impl_->point_vbo);
    glEnableVertexAttribArray(3);
    glVertexAttribPointer(3, 4, GL_FLOAT, GL_FALSE, 4 * sizeof(float), nullptr);
    glBindVertexArray(0);
    GLfloat range[2] = {0, 0};
    glGetFloatv(GL_POINT_SIZE_RANGE, range);
    impl_->max_point_size = range[1];
  }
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
  glDeleteVertexArrays(1, &impl_->quad_vao);
  glDeleteBuffers(1, &impl_->quad_vbo);
  glDeleteBuffers(1, &impl_->sphere_vbo);
  glDeleteVertexArrays(1, &impl_->point_vao);
  glDeleteBuffers(1, &impl_->point_vbo);
  glDeleteProgram(impl_->main_prog);
  glDeleteProgram(impl_->flat_prog);
  glDeleteProgram(impl_->sphere_prog);
  glDeleteProgram(impl_->sphere_fine_prog);
  glDeleteProgram(impl_->sphere_small_prog);
  glDeleteProgram(impl_->sphere_small_fine_prog);
  glDeleteProgram(impl_->sphere_flat_prog);
  glDeleteProgram(impl_->sphere_shadow_prog);
  glDeleteProgram(impl_->sphere_shadow_point_prog);
  delete impl_;
}

namespace {
void fill_mesh(GpuMesh& g, const TriMesh& m, GLenum usage) {
  g.bounds = m.bounds();
  std::vector<float> v;
  v.reserve(m.positions.size() * 10);
  for (std::size_t i = 0; i < m.positions.size(); ++i) {
    const auto& p = m.positions[i];
    const auto& n = m.normals[i];
    const Eigen::Vector4f c = m.colors.empty() ? Eigen::Vector4f::Ones() : m.colors[i];
    v.insert(v.end(), {p.x(), p.y(), p.z(), n.x(), n.y(), n.z(), c.x(), c.y(), c.z(), c.w()});
  }
  glBindVertexArray(g.vao);
  glBindBuffer(GL_ARRAY_BUFFER, g.vbo);
  glBufferData(GL_ARRAY_BUFFER, GLsizeiptr(v.size() * sizeof(float)), v.data(), usage);
  glBindBuffer(GL_ELEMENT_ARRAY_BUFFER, g.ibo);
  glBufferData(GL_ELEMENT_ARRAY_BUFFER, GLsizeiptr(m.indices.size() * sizeof(std::uint32_t)), m.indices.data(), usage);
  const GLsizei stride = 10 * sizeof(float);
  glEnableVertexAttribArray(0);
  glVertexAttribPointer(0, 3, GL_FLOAT, GL_FALSE, stride, nullptr);
  glEnableVertexAttribArray(1);
  glVertexAttribPointer(1, 3, GL_FLOAT, GL_FALSE, stride, reinterpret_cast<void*>(3 * sizeof(float)));
  glEnableVertexAttribArray(2);
  glVertexAttribPointer(2, 4, GL_FLOAT, GL_FALSE, stride, reinterpret_cast<void*>(6 * sizeof(float)));
  glBindVertexArray(0);
  g.count = GLsizei(m.indices.size());
}
}  // namespace

int Renderer::upload(const TriMesh& m) {
  GpuMesh g;
  glGenVertexArrays(1, &g.vao);
  glGenBuffers(1, &g.vbo);
  glGenBuffers(1, &g.ibo);
  fill_mesh(g, m, GL_STATIC_DRAW);
  impl_->meshes.push_back(g);
  return int(impl_->meshes.size()) - 1;
}

void Renderer::replace(int id, const TriMesh& m) { fill_mesh(impl_->meshes.at(std::size_t(id)), m, GL_DYNAMIC_DRAW); }

Eigen::AlignedBox3f Renderer::mesh_bounds(int id) const { return impl_->meshes.at(std::size_t(id)).bounds; }

const Renderer::ShadowBox& Renderer::last_shadow_box() const { return impl_->shadow_box; }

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

Eigen::AlignedBox3f spheres_box(const DrawSpheres& d) {
  Eigen::AlignedBox3f out;
  for (const auto& a : d.at) {
    out.extend(a.head<3>() - Eigen::Vector3f::Constant(a.w()));
    out.extend(a.head<3>() + Eigen::Vector3f::Constant(a.w()));
  }
  return out;
}
}  // namespace

bool Renderer::Impl::fit_shadow_box(const ViewSpec& view, const std::vector<DrawItem>& items,
                                    const std::vector<DrawSpheres>& spheres, const Eigen::Vector3f& light_dir,
                                    float far_d, Eigen::Matrix4f& light_vp, float& texel_world, float& depth_range) {
  const Eigen::Matrix4f V = look_at(view.eye, view.target, view.up);
  const float ty = float(std::tan(view.fovy / 2)), tx = ty * float(view.width) / float(view.height);
  // Is a box at least partly inside the view frustum? (Its camera-space box against the
  // side planes at its far depth: conservative.)
  auto in_view = [&](const Eigen::AlignedBox3f& b) {
    const Eigen::AlignedBox3f c = world_box(b, V);
    if (c.min().z() >= 0) return false;  // behind the eye
    const float zf = -c.min().z();
    return c.max().x() >= -tx * zf && c.min().x() <= tx * zf && c.max().y() >= -ty * zf && c.min().y() <= ty * zf;
  };
  // World boxes of the receivers (everything drawn) and the casters.
  Eigen::AlignedBox3f scene;
  std::vector<Eigen::AlignedBox3f> caster_boxes;
  for (const auto& it : items) {
    const Eigen::AlignedBox3f b = world_box(meshes.at(std::size_t(it.mesh)).bounds, it.model);
    if (b.isEmpty()) continue;
    scene.extend(b);
    if (!it.checker && it.casts_shadow && !it.wire) caster_boxes.push_back(b);
  }
  for (const auto& d : spheres) {
    if (d.at.empty()) continue;
    const Eigen::AlignedBox3f b = spheres_box(d);
    scene.extend(b);
    if (d.casts_shadow) caster_boxes.push_back(b);
  }
  if (caster_boxes.empty()) return false;
  // Where a caster's shadow can fall: its box and the box's projection along the light
  // onto the scene's floor (its lowest point). Casters whose shadow zone is out of view
  // are left out; what the camera sees of the others' zones (cut to the scene) is what
  // the light's box must cover.
  const float floor_z = scene.min().z();
  Eigen::AlignedBox3f zone, casters;
  for (const auto& b : caster_boxes) {
    Eigen::AlignedBox3f z = b;
    for (int k = 0; k < 8; ++k) {
      const Eigen::Vector3f p = b.corner(Eigen::AlignedBox3f::CornerType(k));
      z.extend(p - light_dir * ((p.z() - floor_z) / std::max(light_dir.z(), 1e-3f)));
    }
    casters.extend(b);
    if (in_view(z)) zone.extend(z);
  }
  if (zone.isEmpty()) return false;
  // The view frustum's box, from the eye to the far plane.
  const Eigen::Matrix4f Vinv = V.inverse();
  Eigen::AlignedBox3f frustum;
  for (float d : {0.0f, far_d})
    for (int sx = -1; sx <= 1; sx += 2)
      for (int sy = -1; sy <= 1; sy += 2)
        frustum.extend((Vinv * Eigen::Vector4f(sx * tx * d, sy * ty * d, -d, 1)).head<3>());
  Eigen::AlignedBox3f region = frustum.intersection(scene).intersection(zone);
  if (region.isEmpty()) return false;
  const Eigen::Vector3f c = region.center();
  const Eigen::Matrix4f LV = look_at(c.cast<double>() + light_dir.cast<double>(), c.cast<double>(), Eigen::Vector3d(0, 0, 1));
  Eigen::AlignedBox3f lr = world_box(region, LV), lc = world_box(casters, LV);
  // Casters outside the region's footprint (seen from the light) throw no shadow into it.
  float zmax = lr.max().z(), zmin = lr.min().z();
  if (lc.max().x() >= lr.min().x() && lc.min().x() <= lr.max().x() && lc.max().y() >= lr.min().y() &&
      lc.min().y() <= lr.max().y())
    zmax = std::max(zmax, lc.max().z());
  // Square footprint, its side rounded up to a step of 2^(1/4) and its centre on whole
  // texels, so a moving camera does not make the shadows crawl.
  float side = std::max(lr.sizes().x(), lr.sizes().y()) * 1.02f + 1e-4f;
  side = std::exp2(std::ceil(4.0f * std::log2(side)) / 4.0f);
  const float texel = side / float(shadow_size);
  // Snap in the light's axes of the world origin (the box centre moves with the region).
  const Eigen::Vector3f o = (LV * Eigen::Vector4f(0, 0, 0, 1)).head<3>();
  float cx = 0.5f * (lr.min().x() + lr.max().x()), cy = 0.5f * (lr.min().y() + lr.max().y());
  cx = o.x() + std::round((cx - o.x()) / texel) * texel;
  cy = o.y() + std::round((cy - o.y()) / texel) * texel;
  const float margin = 0.02f * (zmax - zmin) + 1e-3f;
  const float n = -(zmax + margin), f = -(zmin - margin);  // distances along -z of the light view
  light_vp = ortho(cx - side / 2, cx + side / 2, cy - side / 2, cy + side / 2, n, f) * LV;
  shadow_box = {LV, cx - side / 2, cx + side / 2, cy - side / 2, cy + side / 2, n, f};
  texel_world = texel;
  depth_range = f - n;
  return true;
}

// The origin a frame is drawn about: the view's target rounded to a multiple of
// kOriginGrid (an even number of metres, so the ground's 1 m checker keeps its parity).
// The shaders work in single precision: about a world origin 110 m away (where a craft's
// burn takes it), positions lose the tenths of a millimetre that the shadow test, the
// cut face's side test and the spheres' ray hits need, and lit surfaces turn blotchy.
// Drawn about a nearby origin the frame is the same as at the world's origin.
constexpr double kOriginGrid = 16.0;  // [m]

void Renderer::render(const ViewSpec& view, const std::vector<DrawItem>& items, const std::vector<DrawSpheres>& spheres,
                      const std::vector<DrawLine>& lines, bool want_depth, bool want_seg, FrameImages& out) {
  const Eigen::Vector3d o = (view.target / kOriginGrid).array().round().matrix() * kOriginGrid;
  if (o.isZero() || !o.allFinite()) {
    render_about_origin(view, items, spheres, lines, want_depth, want_seg, out);
    return;
  }
  const Eigen::Vector3f of = o.cast<float>();
  ViewSpec v = view;
  v.eye -= o;
  v.target -= o;
  std::vector<DrawItem> it = items;
  for (auto& d : it) {
    d.model.block<3, 1>(0, 3) -= of;
    if (d.clipped) d.clip.w() += d.clip.head<3>().dot(of);  // n.(p + o) + w = n.p + (w + n.o)
  }
  std::vector<DrawSpheres> sp = spheres;
  for (auto& d : sp)
    for (auto& a : d.at) a.head<3>() -= of;
  std::vector<DrawLine> ln = lines;
  for (auto& l : ln)
    for (auto& p : l.points) p -= of;
  render_about_origin(v, it, sp, ln, want_depth, want_seg, out);
}

void Renderer::render_about_origin(const ViewSpec& view, const std::vector<DrawItem>& items,
                                   const std::vector<DrawSpheres>& spheres, const std::vector<DrawLine>& lines,
                                   bool want_depth, bool want_seg, FrameImages& out) {
  Impl& I = *impl_;
  const int w = view.width, h = view.height;
  // Near/far planes from everything drawn.
  float far_d = 1.0f;
  const Eigen::Vector3f eye = view.eye.cast<float>();
  for (const auto& it : items) {
    const auto& b = I.meshes.at(std::size_t(it.mesh)).bounds;
    const Eigen::Vector3f c = (it.model * b.center().homogeneous()).head<3>();
    const float r = b.diagonal().norm() / 2 * it.model.block<3, 3>(0, 0).colwise().norm().maxCoeff();
    far_d = std::max(far_d, (c - eye).norm() + r);
  }
  for (const auto& d : spheres)
    for (const auto& a : d.at) far_d = std::max(far_d, (a.head<3>() - eye).norm() + a.w());
  for (const auto& l : lines)
    for (const auto& p : l.points) far_d = std::max(far_d, (p - eye).norm());
  far_d *= 1.05f;
  const float near_d = std::max(1e-3f, far_d * 2e-5f);
  const Eigen::Matrix4f V = look_at(view.eye, view.target, view.up);
  const Eigen::Matrix4f P = perspective(view.fovy, double(w) / double(h), near_d, far_d);
  const Eigen::Matrix4f VP = P * V;
  const Eigen::Vector3f light_dir = Eigen::Vector3f(0.35f, 0.25f, 1.0f).normalized();  // towards the light
  // The side light: the view's horizontal direction towards the eye turned 45 degrees to
  // the camera's left, raised 25 degrees (from above when the view looks straight down).
  const Eigen::Vector3f side_dir = [&]() -> Eigen::Vector3f {
    Eigen::Vector3d back = view.eye - view.target;
    back.z() = 0;
    if (back.norm() < 1e-9 * std::max(1.0, (view.eye - view.target).norm())) return Eigen::Vector3f(0, 0, 1);
    back.normalize();
    const Eigen::Vector3d left = Eigen::AngleAxisd(-M_PI / 4, Eigen::Vector3d::UnitZ()) * back;
    return Eigen::Vector3d(left * std::cos(25 * M_PI / 180) + Eigen::Vector3d::UnitZ() * std::sin(25 * M_PI / 180))
        .normalized()
        .cast<float>();
  }();

  glEnable(GL_DEPTH_TEST);
  glDisable(GL_CULL_FACE);
  glDisable(GL_BLEND);
  glPolygonMode(GL_FRONT_AND_BACK, GL_FILL);

  // A pixel's angle at the image centre [rad]; the cosine of the angle between the view
  // axis and the image's corners.
  const float pixel_angle = float(2 * std::tan(view.fovy / 2) / h);
  const float cos_corner = [&] {
    const double ty = std::tan(view.fovy / 2), tx = ty * double(w) / double(h);
    return float(1 / std::sqrt(1 + tx * tx + ty * ty));
  }();

  // Draws one item with program `prog` (uModel/uClip set here).
  auto draw_item = [&](GLuint prog, const DrawItem& it) {
    glUniformMatrix4fv(I.loc(prog, "uModel"), 1, GL_FALSE, it.model.data());
    I.set_clip(prog, it.clipped, it.clip);
    if (it.clipped) glEnable(GL_CLIP_DISTANCE0);
    if (it.wire) glPolygonMode(GL_FRONT_AND_BACK, GL_LINE);
    const auto& g = I.meshes[std::size_t(it.mesh)];
    glBindVertexArray(g.vao);
    glDrawElements(GL_TRIANGLES, g.count, GL_UNSIGNED_INT, nullptr);
    if (it.wire) glPolygonMode(GL_FRONT_AND_BACK, GL_FILL);
    if (it.clipped) glDisable(GL_CLIP_DISTANCE0);
  };
  // ---- shadow map
  Eigen::Matrix4f light_vp = Eigen::Matrix4f::Identity();
  float texel_world = 1.0f, depth_range = 1.0f;
  const bool shadows =
      view.shadows && I.fit_shadow_box(view, items, spheres, light_dir, far_d, light_vp, texel_world, depth_range);
  if (shadows) {
    I.ensure_shadow_map();
    glBindFramebuffer(GL_FRAMEBUFFER, I.shadow_fbo);
    glViewport(0, 0, I.shadow_size, I.shadow_size);
    glClear(GL_DEPTH_BUFFER_BIT);
    glUseProgram(I.flat_prog);
    glUniformMatrix4fv(I.loc(I.flat_prog, "uViewProj"), 1, GL_FALSE, light_vp.data());
    for (const auto& it : items) {
      if (it.checker || !it.casts_shadow || it.wire) continue;
      draw_item(I.flat_prog, it);
    }
    const GLuint sp = I.sphere_shadow_prog;
    for (const GLuint p : {I.sphere_shadow_point_prog, sp}) {
      glUseProgram(p);
      glUniformMatrix4fv(I.loc(p, "uViewProj"), 1, GL_FALSE, light_vp.data());
    }
    for (const auto& d : spheres) {
      if (!d.casts_shadow) continue;
      auto& at = I.sorted_spheres;
      at = d.at;
      std::sort(at.begin(), at.end(), [&](const Eigen::Vector4f& a, const Eigen::Vector4f& b) {
        return a.head<3>().dot(light_dir) > b.head<3>().dot(light_dir);
      });
      I.cull_shadowed(at, light_vp, light_dir, texel_world);
      I.draw_spheres(sp, at, I.shadow_box.view, light_vp, true, eye, I.shadow_size, I.shadow_size,
                     kSpherePad * texel_world, texel_world, I.sphere_shadow_point_prog);
    }
  }

  // ---- colour pass (multisampled)
  Target& T = I.target(w, h, std::max(1, view.samples));
  glBindFramebuffer(GL_FRAMEBUFFER, T.ms_fbo);
  glViewport(0, 0, w, h);
  glClearColor(view.background.x(), view.background.y(), view.background.z(), 1.0f);
  glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
  const GLuint mp = I.main_prog;
  // The view and the light, for the meshes' and the spheres' programs.
  for (const GLuint p : {I.sphere_prog, I.sphere_fine_prog, I.sphere_small_prog, I.sphere_small_fine_prog, mp}) {
    glUseProgram(p);
    glUniformMatrix4fv(I.loc(p, "uViewProj"), 1, GL_FALSE, VP.data());
    glUniformMatrix4fv(I.loc(p, "uLightVP"), 1, GL_FALSE, light_vp.data());
    glUniform3fv(I.loc(p, "uLightDir"), 1, light_dir.data());
    glUniform3fv(I.loc(p, "uSideDir"), 1, side_dir.data());
    glUniform3fv(I.loc(p, "uEye"), 1, eye.data());
    glUniform1i(I.loc(p, "uShadows"), shadows ? 1 : 0);
    glUniform1f(I.loc(p, "uTexel"), 1.0f / float(I.shadow_size));
    // Depth bias: about one texel's world size, in the light's depth units.
    glUniform1f(I.loc(p, "uBias"), texel_world / depth_range);
    glUniform1i(I.loc(p, "uShadowMap"), 0);
  }
  glActiveTexture(GL_TEXTURE0);
  glBindTexture(GL_TEXTURE_2D, shadows ? I.shadow_tex : 0);
  const GLint u_nm = I.loc(mp, "uNormalMat"), u_color = I.loc(mp, "uColor"), u_vc = I.loc(mp, "uVertexColors"),
              u_check = I.loc(mp, "uChecker"), u_lit = I.loc(mp, "uLit"), u_cap = I.loc(mp, "uCap"),
              u_capn = I.loc(mp, "uCapN"), u_glow = I.loc(mp, "uGlow");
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
      glUniformMatrix3fv(u_nm, 1, GL_FALSE, nm.data());
      glUniform4fv(u_color, 1, it.color.data());
      glUniform1i(u_vc, it.vertex_colors ? 1 : 0);
      glUniform1i(u_check, it.checker ? 1 : 0);
      glUniform1i(u_lit, it.lit ? 1 : 0);
      glUniform1i(u_cap, it.clipped && it.cap ? 1 : 0);
      glUniform1f(u_glow, it.glow);
      const Eigen::Vector3f capn = -it.clip.head<3>().normalized();
      glUniform3fv(u_capn, 1, capn.data());
      draw_item(mp, it);
    }
    if (pass == 0) I.cull_hidden(spheres, V, VP, eye, w, h, pixel_angle, T.sample_pos);
    for (std::size_t k = 0; k < spheres.size(); ++k) {
      const auto& d = spheres[k];
      if ((d.color.w() < 0.999f) != (pass == 1) || I.visible[k].empty()) continue;
      // A shadow map whose texels are at most half the pixels' width at every sphere of
      // the set (a pixel at view depth z spans z * pixel_angle across the view axis, at
      // least that times cos(corner) across its ray) is read with one tap (kShadeFs).
      const bool fine = shadows && 2 * texel_world <= I.nearest[k] * pixel_angle * cos_corner;
      const GLuint sp = fine ? I.sphere_fine_prog : I.sphere_prog;
      const GLuint small = fine ? I.sphere_small_fine_prog : I.sphere_small_prog;
      for (const GLuint p : {sp, small}) {
        glUseProgram(p);
        glUniform1i(I.loc(p, "uSamples"), GLint(T.sample_pos.size() / 2));
        glUniform2fv(I.loc(p, "uSamplePos"), GLsizei(T.sample_pos.size() / 2), T.sample_pos.data());
        glUniform4fv(I.loc(p, "uColor"), 1, d.color.data());
      }
      I.draw_spheres(sp, I.visible[k], V, VP, false, eye, w, h, kSpherePad, pixel_angle, small);
    }
    glUseProgram(mp);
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
    glUniformMatrix4fv(I.loc(I.flat_prog, "uViewProj"), 1, GL_FALSE, VP.data());
    const GLint col = I.loc(I.flat_prog, "uColor");
    for (const auto& it : items) {
      // Overlays and edges are not part of the scene's depth or labels.
      if (!it.lit || it.wire || !it.labelled) continue;
      const Eigen::Vector4f c(it.seg_color.x(), it.seg_color.y(), it.seg_color.z(), 1.0f);
      glUniform4fv(col, 1, c.data());
      draw_item(I.flat_prog, it);
    }
    const GLuint sp = I.sphere_flat_prog;
    glUseProgram(sp);
    glUniformMatrix4fv(I.loc(sp, "uViewProj"), 1, GL_FALSE, VP.data());
    for (std::size_t k = 0; k < spheres.size(); ++k) {
      const auto& d = spheres[k];
      const Eigen::Vector4f c(d.seg_color.x(), d.seg_color.y(), d.seg_color.z(), 1.0f);
      glUniform4fv(I.loc(sp, "uColor"), 1, c.data());
      I.draw_spheres(sp, I.visible[k], V, VP, false, eye, w, h, kSpherePad, pixel_angle);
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
