#include "engine/render/recorder.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <limits>
#include <map>
#include <sstream>
#include <stdexcept>
#include <unistd.h>

#include <fmt/format.h>

#include "tvsim/error.h"
#include "engine/io/io_error.h"
#include "engine/render/font.h"
#include "engine/render/gl_context.h"
#include "engine/render/mesh.h"
#include "engine/render/png_io.h"
#include "engine/render/renderer.h"
#include "engine/render/volume.h"
#include "engine/spec/element_catalog.h"
#include "tvsim/schedule.h"

namespace tvsim {

namespace fs = std::filesystem;

void segmentation_color(int body_index, unsigned char rgb[3]) {
  if (body_index < 0) { rgb[0] = rgb[1] = rgb[2] = 128; return; }
  // Hues spaced by the golden angle, full saturation, so neighbouring ids differ clearly.
  const double h = std::fmod(0.13 + 0.618033988749895 * body_index, 1.0) * 6.0;
  const double v = body_index % 2 ? 0.75 : 1.0;
  const int i = int(h);
  const double f = h - i;
  double r = 0, g = 0, b = 0;
  switch (i % 6) {
    case 0: r = 1; g = f; break;
    case 1: r = 1 - f; g = 1; break;
    case 2: g = 1; b = f; break;
    case 3: g = 1 - f; b = 1; break;
    case 4: r = f; b = 1; break;
    default: r = 1; b = 1 - f; break;
  }
  rgb[0] = (unsigned char)std::lround(r * v * 255);
  rgb[1] = (unsigned char)std::lround(g * v * 255);
  rgb[2] = (unsigned char)std::lround(b * v * 255);
}

namespace {

constexpr double kSmallSubjectPx = 3.0;  // [px] a subject's projected radius under this is "too small"

Eigen::Matrix4f to_matrix(const Pose& p) {
  Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
  m.block<3, 3>(0, 0) = p.q.normalized().toRotationMatrix();
  m.block<3, 1>(0, 3) = p.p;
  return m.cast<float>();
}

// A link of a body named in an overlay or camera: "body" or "body/link".
struct LinkRef {
  std::string body;
  int link = -1;
};

LinkRef parse_link(const SceneSpec& spec, const std::string& text, const SourceLoc& loc, const std::string& element) {
  LinkRef r;
  const auto slash = text.find('/');
  r.body = text.substr(0, slash);
  const std::string link = slash == std::string::npos ? "" : text.substr(slash + 1);
  const MultibodySpec* b = spec.body(r.body);
  if (!b) throw InputError(loc, element, "no body named '" + r.body + "'");
  r.link = b->link_index(link);
  if (r.link == -2) throw InputError(loc, element, "body '" + r.body + "' has no link named '" + link + "'");
  return r;
}

std::vector<std::string> split_words(const std::string& s) {
  std::istringstream in(s);
  std::vector<std::string> out;
  for (std::string w; in >> w;) out.push_back(w);
  return out;
}

Eigen::Vector4f rgba_param(const ParamMap& p, const std::string& key, const Eigen::Vector4f& fallback) {
  if (!p.has(key)) return fallback;
  const Eigen::VectorXd v = p.vector(key);
  if (v.size() != 3 && v.size() != 4) p.fail(key, "expected 3 or 4 numbers (r g b [a]) in [0, 1]");
  for (int i = 0; i < v.size(); ++i)
    if (v[i] < 0 || v[i] > 1) p.fail(key, "expected colour components in [0, 1]");
  return {float(v[0]), float(v[1]), float(v[2]), v.size() == 4 ? float(v[3]) : 1.0f};
}

struct Trail {
  std::string name;
  bool from_channels = false;
  LinkRef link;
  Vec3 point = Vec3::Zero();         // in the link frame
  std::vector<std::string> channels;  // world x, y, z
  Eigen::Vector4f color;
  std::size_t length = 400;
  std::vector<Eigen::Vector3f> points;
  SourceLoc loc;
};

struct Arrow {
  std::string name;
  std::vector<std::string> channels;  // vector components
  bool has_at = false;
  LinkRef at;
  Vec3 offset = Vec3::Zero();         // origin in the link frame
  Vec3 origin = Vec3::Zero();         // world origin when no link is given
  bool body_frame = false;            // components in the link's axes
  double scale = 1.0;                 // [m per unit]
  Eigen::Vector4f color;
  SourceLoc loc;
};

struct AxesOverlay {
  LinkRef link;
  double length = 0.3;  // [m]
};

struct VisualItem {
  std::string body;
  int body_index = -1;
  int link = -1;
  bool is_static = false;
  bool collision = false;  // a collision shape no visual covers
  int mesh = -1;        // index into the recorder's meshes
  Eigen::Matrix4f local = Eigen::Matrix4f::Identity();  // link_T_geometry
  DrawItem draw;
  SourceLoc loc;
};

// How collision shapes that no visual covers are drawn.
enum class CollisionStyle { Muted, Wire, Hidden };

struct Camera {
  CameraSpec spec;
  LinkRef target;
  bool has_target = false;
  std::string dir;
  StepSchedule schedule;  // its frames, in steps (tvsim/schedule.h)
  long next_frame = 0;     // the number of its next frame
  long frames = 0;
  long blank = 0, empty = 0;
  long out_of_view = 0, too_small = 0;  // frames where the subject is outside / a few pixels
  bool warned_com = false;
  std::vector<std::pair<std::string, int>> hide;  // (body, link) whose visuals are not drawn; link -2 = all
  CollisionStyle collisions = CollisionStyle::Muted;
  bool show_particles = false, show_payload = false, show_fuel = false;
  double plume_scale = 0.15;  // [m / sqrt(N)] plume length at full throttle per sqrt of the thrust
  std::vector<char32_t> missing_glyphs;
  bool warned_utf8 = false;
  double render_s = 0.0;
  int samples = 4;
  bool shadows = true;
  bool show_time = true;
  int text_scale = 2;
  std::string text;
  std::vector<Trail> trails;
  std::vector<Arrow> arrows;
  std::vector<AxesOverlay> axes;
  std::string video;
};

bool on_path(const std::string& exe) {
  const char* path = std::getenv("PATH");
  if (!path) return false;
  std::stringstream ss(path);
  for (std::string dir; std::getline(ss, dir, ':');) {
    if (dir.empty()) continue;
    const fs::path p = fs::path(dir) / exe;
    if (::access(p.c_str(), X_OK) == 0) return true;
  }
  return false;
}

std::string shell_quote(const std::string& s) {
  std::string out = "'";
  for (char c : s) {
    if (c == '\'') out += "'\\''";
    else out += c;
  }
  return out + "'";
}

}  // namespace

struct FrameRecorder::Impl {
  const SceneSpec* spec = nullptr;  // only during create()
  double dt = 1.0;                   // the scene's physics step [s]
  std::vector<std::string> body_names;
  std::string out_dir;
  std::vector<TriMesh> cpu_meshes;
  std::map<std::string, int> mesh_cache;  // path|scale -> mesh index
  std::vector<VisualItem> visuals;
  std::vector<Camera> cameras;
  std::unique_ptr<GlContext> gl;
  std::unique_ptr<Renderer> renderer;
  std::unique_ptr<PngWriterQueue> writer;
  std::vector<int> gpu_mesh;  // cpu mesh -> renderer id
  std::vector<std::pair<Eigen::Vector3f, float>> mesh_sphere;  // cpu mesh -> bounding sphere (centre, radius)
  int arrow_shaft = -1, arrow_head = -1;
  std::string gl_desc;
  std::vector<std::string> warnings;
  std::vector<std::string> write_errors;  // frames that could not be written
  std::map<std::pair<std::string, int>, Pose> pose_map;
  std::map<std::string, Vec3> com_map;
  const Drawables* drawables = nullptr;  // during capture()
  FrameImages images;
  std::unique_ptr<Font> font;
  // Meshes of what the physics holds: a unit cone (plumes), and per container shape its
  // shell and its liquid. Particles and slosh masses are the renderer's spheres.
  int unit_cone = -1;
  std::map<std::string, std::pair<int, int>> container_meshes;  // shape key -> (shell, liquid)
  std::vector<int> stream_meshes;                                // replaced every frame
  std::map<std::string, int> drawable_seg;                       // drawable name -> segmentation index
  // Readouts (overlay keys particles, payload, fuel): label and the channel it shows.
  struct Readout { std::string label, channel, unit, format; };
  std::map<std::string, std::vector<Readout>> readouts;  // by overlay: "particles", "payload", "fuel"

  // GL objects belong to this recorder's context, which need not be current (two runs in
  // one process): make it current before the renderer deletes them.
  ~Impl() {
    writer.reset();
    if (gl && renderer) {
      try {
        gl->make_current();
      } catch (const std::exception&) {
      }
      renderer.reset();
    }
  }

  int mesh_for(const GeometrySpec& g) {
    std::string key;
    if (g.kind == GeometrySpec::Kind::Mesh && g.mesh_data) {
      key = fmt::format("data|{}", static_cast<const void*>(g.mesh_data.get()));
    } else if (g.kind == GeometrySpec::Kind::Mesh) {
      key = fmt::format("mesh|{}|{}|{}|{}", g.mesh, g.scale.x(), g.scale.y(), g.scale.z());
    } else {
      key = fmt::format("prim|{}|{}|{}|{}|{}|{}", int(g.kind), g.size.x(), g.size.y(), g.size.z(), g.radius, g.length);
    }
    auto it = mesh_cache.find(key);
    if (it != mesh_cache.end()) return it->second;
    cpu_meshes.push_back(geometry_mesh(g, 32, spec ? spec->allowed_roots : std::vector<std::string>{}));
    const int id = int(cpu_meshes.size()) - 1;
    mesh_cache[key] = id;
    return id;
  }

  void add_visual(const GeometrySpec& g, const std::string& body, int body_index, int link, bool is_static) {
    VisualItem v;
    v.body = body;
    v.body_index = body_index;
    v.link = link;
    v.is_static = is_static;
    v.loc = g.loc;
    v.mesh = mesh_for(g);
    v.local = to_matrix(g.origin);
    const TriMesh& m = cpu_meshes[std::size_t(v.mesh)];
    v.draw.vertex_colors = g.kind == GeometrySpec::Kind::Mesh && !g.rgba_set && !m.colors.empty();
    v.draw.color = g.rgba.cast<float>();
    v.draw.checker = g.kind == GeometrySpec::Kind::Plane;
    unsigned char c[3];
    segmentation_color(is_static ? -1 : body_index, c);
    v.draw.seg_color = Eigen::Vector3f(c[0], c[1], c[2]) / 255.0f;
    visuals.push_back(v);
  }

  // A collision shape is covered when a visual of the same link has its kind, size and
  // origin: then it is already drawn.
  static bool same_geometry(const GeometrySpec& a, const GeometrySpec& b) {
    if (a.kind != b.kind || a.kind == GeometrySpec::Kind::Mesh) return a.kind == b.kind && a.mesh == b.mesh && a.origin.p.isApprox(b.origin.p, 1e-9);
    const bool pose = (a.origin.p - b.origin.p).norm() < 1e-9 && a.origin.q.angularDistance(b.origin.q) < 1e-9;
    return pose && (a.size - b.size).norm() < 1e-9 && std::abs(a.radius - b.radius) < 1e-12 && std::abs(a.length - b.length) < 1e-12;
  }

  void add_collisions(const std::vector<GeometrySpec>& collisions, const std::vector<GeometrySpec>& visuals,
                      const std::string& body, int body_index, int link) {
    for (const auto& g : collisions) {
      bool covered = false;
      for (const auto& v : visuals) covered = covered || same_geometry(g, v);
      if (covered || g.kind == GeometrySpec::Kind::Plane) continue;
      add_visual(g, body, body_index, link, false);
      visuals_back_collision();
    }
  }
  void visuals_back_collision() {
    VisualItem& v = visuals.back();
    v.collision = true;
    v.draw.vertex_colors = false;
    v.draw.color = Eigen::Vector4f(0.62f, 0.66f, 0.74f, 0.38f);  // muted and translucent: what is inside shows
    v.draw.casts_shadow = false;
  }

  int seg_index(const std::string& drawable_name) {
    auto it = drawable_seg.find(drawable_name);
    if (it != drawable_seg.end()) return it->second;
    const int i = int(body_names.size() + drawable_seg.size());
    drawable_seg[drawable_name] = i;
    return i;
  }
  Eigen::Vector3f seg_of(const std::string& drawable_name) {
    unsigned char c[3];
    segmentation_color(seg_index(drawable_name), c);
    return Eigen::Vector3f(c[0], c[1], c[2]) / 255.0f;
  }

  void parse_overlays(Camera& cam) {
    const ParamMap& p = cam.spec.overlays;
    cam.show_time = p.boolean("time", true);
    cam.text = p.string("text", "");
    cam.text_scale = int(p.integer("text_scale", cam.spec.height >= 700 ? 3 : 2));
    if (cam.text_scale < 1 || cam.text_scale > 8) p.fail("text_scale", "expected an integer in [1, 8]");
    cam.samples = int(p.integer("msaa", 4));
    if (cam.samples != 1 && cam.samples != 2 && cam.samples != 4) p.fail("msaa", "expected 1, 2 or 4 samples");
    cam.shadows = p.boolean("shadows", true);
    {
      const std::string c = p.string("collisions", "muted");
      if (c == "muted") cam.collisions = CollisionStyle::Muted;
      else if (c == "wire") cam.collisions = CollisionStyle::Wire;
      else if (c == "hidden") cam.collisions = CollisionStyle::Hidden;
      else p.fail("collisions", "expected muted, wire or hidden, got '" + c + "'");
    }
    if (p.has("hide"))
      for (const auto& w : split_words(p.string("hide"))) {
        const LinkRef r = parse_link(*spec, w, p.loc_of("hide"), "camera");
        cam.hide.emplace_back(r.body, w.find('/') == std::string::npos ? -2 : r.link);
      }
    cam.show_particles = p.boolean("particles", false);
    cam.show_payload = p.boolean("payload", false);
    cam.show_fuel = p.boolean("fuel", false);
    for (const auto& [overlay, shown] : {std::pair<const char*, bool>{"particles", cam.show_particles},
                                         {"payload", cam.show_payload}, {"fuel", cam.show_fuel}})
      if (shown && readouts[overlay].empty())
        p.fail(overlay, fmt::format("the scene has nothing to show here (no {})", kinds_with_overlay(overlay)));
    cam.plume_scale = p.positive("plume_scale", 0.15);
    if (!cam.text.empty()) check_text(cam, cam.text);
    if (p.has("axes")) {
      const double len = p.positive("axes_length", 0.3);
      for (const auto& w : split_words(p.string("axes"))) cam.axes.push_back({parse_link(*spec, w, p.loc_of("axes"), "camera"), len});
    } else if (p.has("axes_length")) {
      p.positive("axes_length");
    }
    // Named trails and arrows: keys "trail.<name>.<field>", "arrow.<name>.<field>".
    std::map<std::string, bool> trail_names, arrow_names;
    for (const auto& [key, value] : p.values()) {
      const auto d1 = key.find('.');
      const auto d2 = d1 == std::string::npos ? std::string::npos : key.rfind('.');
      if (d1 == std::string::npos || d2 == d1) continue;
      const std::string kind = key.substr(0, d1), name = key.substr(d1 + 1, d2 - d1 - 1);
      if (kind == "trail") trail_names[name] = true;
      if (kind == "arrow") arrow_names[name] = true;
    }
    static const Eigen::Vector4f palette[] = {{1.0f, 0.85f, 0.2f, 1}, {0.2f, 0.9f, 1.0f, 1}, {1.0f, 0.4f, 0.8f, 1}, {0.5f, 1.0f, 0.4f, 1}};
    int k = 0;
    for (const auto& [name, unused] : trail_names) {
      const std::string pre = "trail." + name + ".";
      Trail t;
      t.name = name;
      t.loc = p.loc_of(pre + "link");
      t.color = rgba_param(p, pre + "rgba", palette[k++ % 4]);
      const long length = p.integer(pre + "length", 400);
      if (length < 1 || length > 1000000) p.fail(pre + "length", "expected a number of points from 1 to 1000000");
      t.length = std::size_t(length);
      if (p.has(pre + "channels")) {
        t.from_channels = true;
        t.channels = split_words(p.string(pre + "channels"));
        t.loc = p.loc_of(pre + "channels");
        if (t.channels.size() != 3) p.fail(pre + "channels", "expected three channel names (world x y z)");
      } else if (p.has(pre + "link")) {
        t.link = parse_link(*spec, p.string(pre + "link"), p.loc_of(pre + "link"), "camera");
        t.point = p.vec3(pre + "point", Vec3::Zero());
      } else {
        p.fail(pre + "link", "a trail needs 'link' (body or body/link, with 'point') or 'channels'");
      }
      cam.trails.push_back(std::move(t));
    }
    for (const auto& [name, unused] : arrow_names) {
      const std::string pre = "arrow." + name + ".";
      Arrow a;
      a.name = name;
      a.loc = p.loc_of(pre + "channels");
      a.channels = split_words(p.string(pre + "channels"));
      if (a.channels.size() != 3) p.fail(pre + "channels", "expected three channel names (x y z)");
      if (p.has(pre + "at")) {
        a.has_at = true;
        a.at = parse_link(*spec, p.string(pre + "at"), p.loc_of(pre + "at"), "camera");
        a.offset = p.vec3(pre + "offset", Vec3::Zero());
      } else {
        a.origin = p.vec3(pre + "origin", Vec3::Zero());
      }
      const std::string frame = p.string(pre + "frame", "world");
      if (frame != "world" && frame != "body") p.fail(pre + "frame", "expected 'world' or 'body'");
      a.body_frame = frame == "body";
      if (a.body_frame && !a.has_at) p.fail(pre + "frame", "'body' needs 'at' (the link whose axes the components use)");
      a.scale = p.number(pre + "scale", 1.0);
      a.color = rgba_param(p, pre + "rgba", palette[(k++ + 1) % 4]);
      cam.arrows.push_back(std::move(a));
    }
    p.reject_unread();
  }

  // The readouts the scene's elements offer: what the element catalog says each kind
  // shows in which overlay (engine/spec/element_catalog.cc), with the channels' names as the
  // effectors declare them.
  void collect_readouts(const SceneSpec& s) {
    for (const auto& e : s.elements) {
      const ElementKind* k = find_element_kind(e.kind);
      if (!k) continue;
      std::string body = e.body;
      if (body.empty() && s.bodies.size() == 1) body = s.bodies.front().name;
      const std::string n = e.name.empty() ? k->default_name : e.name;
      // <p> in a suffix: parameter p's value as given, or its declared default.
      auto fill = [&](std::string text) {
        for (size_t a = text.find('<'); a != std::string::npos; a = text.find('<', a + 1)) {
          const size_t b = text.find('>', a);
          if (b == std::string::npos) break;
          const std::string p = text.substr(a + 1, b - a - 1);
          std::string v = p == "name" ? n : "";
          if (p != "name") {
            auto it = e.params.values().find(p);
            const ParamDecl* d = k->params ? k->params->find(p) : nullptr;
            v = it != e.params.values().end() ? it->second.raw : d ? d->default_value : "?";
          }
          text.replace(a, b - a + 1, v);
        }
        return text;
      };
      for (const ReadoutDecl& r : k->readouts) {
        const ChannelDecl& c = k->channel(r.channel);
        // The channel's name from its pattern: <body>, <name> of this element.
        std::string channel = c.pattern;
        for (const auto& [from, to] : {std::pair<std::string, std::string>{"<body>", body}, {"<name>", n}})
          for (size_t a = channel.find(from); a != std::string::npos; a = channel.find(from, a + to.size()))
            channel.replace(a, from.size(), to);
        readouts[r.overlay].push_back({fill(r.label), channel, fill(r.suffix), r.format});
      }
    }
  }

  // The kinds that offer an overlay, for the message when a scene has none of them.
  static std::string kinds_with_overlay(const std::string& overlay) {
    std::string out;
    for (const ElementKind& k : element_catalog())
      for (const ReadoutDecl& r : k.readouts)
        if (r.overlay == overlay && out.find("<" + k.name + ">") == std::string::npos)
          out += (out.empty() ? "<" : " or <") + k.name + ">";
    return out;
  }

  // Warns once per camera about characters the font lacks and invalid UTF-8.
  void check_text(Camera& cam, const std::string& text) {
    bool invalid = false;
    for (char32_t c : decode_utf8(text, &invalid)) {
      if (c == ' ' || c == 0xFFFD || font->has_glyph(c)) continue;
      if (std::find(cam.missing_glyphs.begin(), cam.missing_glyphs.end(), c) != cam.missing_glyphs.end()) continue;
      cam.missing_glyphs.push_back(c);
      warnings.push_back(fmt::format("camera '{}': text \"{}\": the font {} ({}) has no glyph for {}; it is drawn as a box",
                                     cam.spec.name, text, font->family(), fs::path(font->file()).filename().string(),
                                     code_point_name(c)));
    }
    if (invalid && !cam.warned_utf8) {
      cam.warned_utf8 = true;
      warnings.push_back(fmt::format("camera '{}': text is not valid UTF-8; invalid bytes are drawn as U+FFFD", cam.spec.name));
    }
  }

  Pose pose_of(const std::string& body, int link, bool& found) const {
    auto it = pose_map.find({body, link});
    found = it != pose_map.end();
    if (found) return it->second;
    return Pose{};
  }

  void arrow_items(const Vec3& from, const Vec3& vec, const Eigen::Vector4f& color, double shaft_radius,
                   std::vector<DrawItem>& items) const {
    const double len = vec.norm();
    if (!(len > 1e-9) || !std::isfinite(len)) return;
    const Vec3 dir = vec / len;
    const double head = std::min(0.3 * len, 6.0 * shaft_radius);
    const Quat q = Quat::FromTwoVectors(Vec3::UnitZ(), dir);
    Eigen::Affine3d T = Eigen::Translation3d(from) * q;
    DrawItem shaft;
    shaft.mesh = arrow_shaft;
    // Unit shaft: cylinder of radius 1 and length 1 centred on z = 0.5.
    shaft.model = (T * Eigen::Translation3d(0, 0, (len - head) / 2) *
                   Eigen::Scaling(shaft_radius, shaft_radius, std::max(len - head, 1e-6))).matrix().cast<float>();
    shaft.color = color;
    shaft.lit = false;  // flat colour; unlit items stay out of the depth and segmentation images
    shaft.casts_shadow = false;
    DrawItem tip = shaft;
    tip.mesh = arrow_head;
    tip.model = (T * Eigen::Translation3d(0, 0, len - head) * Eigen::Scaling(2.5 * shaft_radius, 2.5 * shaft_radius, head))
                    .matrix().cast<float>();
    items.push_back(shaft);
    items.push_back(tip);
  }

  double channel(const ChannelLookup& lookup, const std::string& name, const SourceLoc& loc, const std::string& what) const {
    double v = 0.0;
    if (!lookup || !lookup(name, v))
      throw InputError(loc, "camera", what + ": channel '" + name + "' is not in the log");
    return v;
  }

  bool hidden(const Camera& cam, const VisualItem& v) const {
    for (const auto& [body, link] : cam.hide)
      if (v.body == body && (link == -2 || link == v.link)) return true;
    return false;
  }

  std::pair<int, int> container_mesh(const Drawables::Container& c) {
    const bool cyl = c.shape == Drawables::Container::Shape::Cylinder;
    const std::string key = fmt::format("{}|{}|{}|{}", cyl, c.radius, c.length, c.open_top);
    auto it = container_meshes.find(key);
    if (it != container_meshes.end()) return it->second;
    const float R = float(c.radius), L = float(c.length);
    TriMesh shell = cyl ? (c.open_top ? make_open_cylinder(R, L, 40) : make_cylinder(R, L, 40)) : make_sphere(R, 40);
    // The liquid a little inside the wall, so the two do not fight for the same depth.
    const float k = 0.985f;
    TriMesh liquid = cyl ? make_cylinder(k * R, k * L, 40) : make_sphere(k * R, 40);
    const std::pair<int, int> ids{renderer->upload(shell), renderer->upload(liquid)};
    container_meshes[key] = ids;
    return ids;
  }

  // Items for what the physics holds (Drawables), appended to the scene's items.
  void drawable_items(const Camera& cam, const ViewSpec& view, std::vector<DrawItem>& items,
                      std::vector<DrawSpheres>& spheres, std::vector<DrawLine>& lines) {
    if (!drawables) return;
    const Drawables& D = *drawables;
    static const Eigen::Vector4f water(0.22f, 0.52f, 0.95f, 1.0f);
    const double f_px = (view.height / 2.0) / std::tan(view.fovy / 2);
    for (const auto& sp : D.spheres) {
      DrawSpheres d;
      d.at.reserve(sp.centers.size());
      for (const auto& c : sp.centers)
        if (c.allFinite()) d.at.emplace_back(float(c.x()), float(c.y()), float(c.z()), float(sp.radius));
      d.color = Eigen::Vector4f(0.25f, 0.58f, 1.0f, 1.0f);
      d.seg_color = seg_of(sp.name);
      spheres.push_back(std::move(d));
    }
    for (const auto& c : D.containers) {
      const auto [shell_mesh, liquid_mesh] = container_mesh(c);
      const Eigen::Matrix4f M = to_matrix(c.pose);
      DrawItem shell;
      shell.mesh = shell_mesh;
      shell.model = M;
      shell.color = Eigen::Vector4f(0.85f, 0.85f, 0.9f, 0.22f);
      shell.casts_shadow = false;
      shell.labelled = false;  // the labels show the liquid inside
      items.push_back(shell);
      if (!(c.fill > 1e-6)) continue;
      DrawItem liq;
      liq.mesh = liquid_mesh;
      liq.model = M;
      liq.color = water;
      liq.glow = 0.3f;  // a liquid in the shade still reads as liquid
      liq.seg_color = seg_of(c.name + ".liquid");
      if (c.fill < 1.0 - 1e-9) {
        const Vec3 up_local = c.pose.q.conjugate() * c.up.normalized();
        const ContainerShape shape{c.shape == Drawables::Container::Shape::Cylinder, 0.985 * c.radius, 0.985 * c.length};
        const double s = liquid_level(shape, up_local, c.fill);
        const Vec3 up = c.up.normalized();
        // Keep up . (p - centre) <= s.
        liq.clipped = true;
        liq.cap = true;
        liq.clip = Eigen::Vector4f(float(-up.x()), float(-up.y()), float(-up.z()), float(up.dot(c.pose.p) + s));
      }
      items.push_back(liq);
    }
    // A slosh mass is a true sphere (an impostor, as the particles are), a set of its own
    // for its own label in the segmentation image.
    for (const auto& m : D.masses) {
      if (!m.position.allFinite()) continue;
      DrawSpheres b;
      b.at.emplace_back(float(m.position.x()), float(m.position.y()), float(m.position.z()),
                        float(std::max(m.radius, 0.01)));
      b.color = Eigen::Vector4f(1.0f, 0.55f, 0.12f, 1.0f);
      b.seg_color = seg_of(m.name);
      spheres.push_back(std::move(b));
      lines.push_back({{m.anchor.cast<float>(), m.position.cast<float>()}, Eigen::Vector4f(1.0f, 0.8f, 0.4f, 1.0f), 2.0f});
    }
    std::size_t si = 0;
    for (const auto& st : D.streams) {
      if (st.points.size() < 2) continue;
      std::vector<Eigen::Vector3f> p;
      std::vector<float> r;
      // At least 0.7 px across the radius, so a thin jet reads as a line, not dots.
      for (std::size_t i = 0; i < st.points.size() && i < st.radii.size(); ++i) {
        p.push_back(st.points[i].cast<float>());
        r.push_back(float(std::max(st.radii[i], 0.7 * (st.points[i] - view.eye).norm() / f_px)));
      }
      if (si == stream_meshes.size()) stream_meshes.push_back(renderer->upload(make_tube(p, r)));
      else renderer->replace(stream_meshes[si], make_tube(p, r));
      DrawItem d;
      d.mesh = stream_meshes[si++];
      d.color = water;
      d.glow = 0.3f;
      d.seg_color = seg_of(st.name + ".stream");
      items.push_back(d);
    }
    for (const auto& pl : D.plumes) {
      if (!(pl.throttle > 1e-6) || !pl.origin.allFinite() || !pl.direction.allFinite()) continue;
      const double len = cam.plume_scale * std::sqrt(std::max(pl.thrust_max, 0.0)) * std::min(pl.throttle, 1.0);
      if (!(len > 1e-4)) continue;
      const Vec3 e = pl.direction.normalized();
      // Cone apex at the nozzle, widening along the exhaust; a bright core inside.
      for (int core = 0; core < 2; ++core) {
        const double l = core ? 0.6 * len : len, rad = (core ? 0.12 : 0.25) * len;
        DrawItem d;
        d.mesh = unit_cone;
        const Eigen::Affine3d T = Eigen::Translation3d(pl.origin + l * e) * Quat::FromTwoVectors(Vec3::UnitZ(), -e) *
                                  Eigen::Scaling(rad, rad, l);
        d.model = T.matrix().cast<float>();
        d.color = core ? Eigen::Vector4f(1.0f, 0.95f, 0.75f, 0.85f) : Eigen::Vector4f(1.0f, 0.55f, 0.15f, 0.55f);
        d.lit = false;
        d.casts_shadow = false;
        items.push_back(d);
      }
    }
  }

  // The subject a camera is about: its body's visuals (or, without a body, every body's),
  // as a world bounding sphere.
  bool subject_sphere(const Camera& cam, const std::vector<DrawItem>& items, const std::vector<int>& owner,
                      Vec3& centre, double& radius) const {
    // Each visual's bounding sphere in the world; then a sphere around all of them.
    std::vector<std::pair<Vec3, double>> spheres;
    Eigen::AlignedBox3d box;
    for (std::size_t i = 0; i < owner.size(); ++i) {
      const VisualItem& v = visuals[std::size_t(owner[i])];
      if (v.is_static || v.collision) continue;
      if (cam.has_target && v.body != cam.target.body) continue;
      const auto& [c, r] = mesh_sphere[std::size_t(v.mesh)];
      const Eigen::Matrix4f& M = items[i].model;
      const Vec3 cw = (M * c.homogeneous()).head<3>().cast<double>();
      const double rw = double(r * M.block<3, 3>(0, 0).colwise().norm().maxCoeff());
      spheres.emplace_back(cw, rw);
      box.extend(Vec3(cw - Vec3::Constant(rw)));
      box.extend(Vec3(cw + Vec3::Constant(rw)));
    }
    if (spheres.empty()) return false;
    centre = spheres.size() == 1 ? spheres[0].first : Vec3(box.center());
    radius = 0.0;
    for (const auto& [c, r] : spheres) radius = std::max(radius, (c - centre).norm() + r);
    return true;
  }

  void render_camera(Camera& cam, double t, const ChannelLookup& lookup) {
    const CameraSpec& cs = cam.spec;
    ViewSpec view;
    view.width = cs.width;
    view.height = cs.height;
    view.fovy = cs.fovy;
    view.up = cs.up;
    view.background = cs.background.cast<float>();
    view.samples = cam.samples;
    view.shadows = cam.shadows;
    view.eye = cs.eye;
    view.target = cs.target;
    Vec3 tracked = Vec3::Zero();
    if (cam.has_target) {
      bool found = false;
      const Pose p = pose_of(cam.target.body, cam.target.link, found);
      if (!found) throw RunError(fmt::format("camera '{}': no pose for body '{}'", cs.name, cam.target.body));
      tracked = p.p;
      if (cs.track == CameraSpec::Track::Com) {
        auto it = com_map.find(cam.target.body);
        if (it != com_map.end() && it->second.allFinite()) tracked = it->second;
        else if (!cam.warned_com) {
          cam.warned_com = true;
          warnings.push_back(fmt::format("camera '{}': the world gives no centre of mass for body '{}'; tracking its base origin",
                                         cs.name, cam.target.body));
        }
      }
      view.target = tracked + cs.target;
      if (cs.mode == CameraSpec::Mode::Follow) view.eye = tracked + cs.eye;
    }
    std::vector<DrawItem> items;
    std::vector<int> owner;  // visual index of each scene item
    items.reserve(visuals.size() + 16);
    for (std::size_t vi = 0; vi < visuals.size(); ++vi) {
      const auto& v = visuals[vi];
      if (hidden(cam, v)) continue;
      if (v.collision && cam.collisions == CollisionStyle::Hidden) continue;
      DrawItem d = v.draw;
      d.mesh = gpu_mesh[std::size_t(v.mesh)];
      if (v.collision && cam.collisions == CollisionStyle::Wire) {
        d.wire = true;
        d.lit = false;
        d.color = Eigen::Vector4f(0.75f, 0.8f, 0.9f, 1.0f);
      }
      if (v.is_static) {
        d.model = v.local;
      } else {
        bool found = false;
        const Pose p = pose_of(v.body, v.link, found);
        if (!found) continue;
        d.model = to_matrix(p) * v.local;
      }
      items.push_back(d);
      owner.push_back(int(vi));
    }
    // Keeping the subject framed: its bounding sphere fills `fit` of the image height,
    // by distance along the eye offset (follow) or by zoom (look_at).
    if (cs.fit > 0 && cam.has_target) {
      Vec3 c;
      double r = 0;
      // The subject's bounds including hidden visuals: a cut-away view frames the same craft.
      std::vector<DrawItem> all;
      std::vector<int> all_owner;
      for (std::size_t vi = 0; vi < visuals.size(); ++vi) {
        const auto& v = visuals[vi];
        if (v.is_static || v.body != cam.target.body) continue;
        bool found = false;
        const Pose p = pose_of(v.body, v.link, found);
        if (!found) continue;
        DrawItem d;
        d.mesh = gpu_mesh[std::size_t(v.mesh)];
        d.model = to_matrix(p) * v.local;
        all.push_back(d);
        all_owner.push_back(int(vi));
      }
      if (subject_sphere(cam, all, all_owner, c, r) && r > 0) {
        const double reach = r + (c - tracked).norm();  // the sphere about the tracked point
        if (cs.mode == CameraSpec::Mode::Follow) {
          const Vec3 dir = cs.eye.norm() > 1e-12 ? Vec3(cs.eye.normalized()) : Vec3(1, -1, 0.6).normalized();
          view.eye = view.target + dir * (reach / (cs.fit * std::tan(cs.fovy / 2)));
        } else {
          const double d = (view.target - view.eye).norm();
          view.fovy = std::clamp(2.0 * std::atan(reach / (cs.fit * std::max(d, 1e-9))), 1e-3, 3.0);
        }
      }
    }
    const std::size_t scene_items = items.size();
    std::vector<DrawLine> lines;
    std::vector<DrawSpheres> spheres;
    drawable_items(cam, view, items, spheres, lines);
    const std::size_t physics_items = items.size();
    // Trails: append this frame's point, draw the history.
    for (auto& tr : cam.trails) {
      Vec3 w;
      if (tr.from_channels) {
        for (int i = 0; i < 3; ++i) w[i] = channel(lookup, tr.channels[std::size_t(i)], tr.loc, "trail '" + tr.name + "'");
      } else {
        bool found = false;
        const Pose p = pose_of(tr.link.body, tr.link.link, found);
        if (!found) continue;
        w = p.apply(tr.point);
      }
      if (w.allFinite()) tr.points.push_back(w.cast<float>());
      if (tr.points.size() > tr.length) tr.points.erase(tr.points.begin(), tr.points.begin() + long(tr.points.size() - tr.length));
      lines.push_back({tr.points, tr.color, 2.0f});
    }
    // Scale of the scene, for arrow thickness.
    double extent = 0.1;
    for (std::size_t i = 0; i < scene_items; ++i) {
      if (items[i].checker) continue;
      const auto b = renderer->mesh_bounds(items[i].mesh);
      extent = std::max(extent, double(b.diagonal().norm()));
    }
    const double shaft_r = 0.008 * extent;
    for (const auto& a : cam.arrows) {
      Vec3 v;
      for (int i = 0; i < 3; ++i) v[i] = channel(lookup, a.channels[std::size_t(i)], a.loc, "arrow '" + a.name + "'");
      Vec3 from = a.origin;
      if (a.has_at) {
        bool found = false;
        const Pose p = pose_of(a.at.body, a.at.link, found);
        if (!found) continue;
        from = p.apply(a.offset);
        if (a.body_frame) v = p.q * v;
      }
      arrow_items(from, v * a.scale, a.color, shaft_r, items);
    }
    for (const auto& ax : cam.axes) {
      bool found = false;
      const Pose p = pose_of(ax.link.body, ax.link.link, found);
      if (!found) continue;
      const Mat3 R = p.q.toRotationMatrix();
      const Eigen::Vector4f col[3] = {{0.95f, 0.2f, 0.2f, 1}, {0.2f, 0.9f, 0.2f, 1}, {0.25f, 0.45f, 1.0f, 1}};
      for (int i = 0; i < 3; ++i) arrow_items(p.p, R.col(i) * ax.length, col[i], shaft_r * 0.7, items);
    }

    const auto t0 = std::chrono::steady_clock::now();
    renderer->render(view, items, spheres, lines, cs.depth, cs.segmentation, images);
    const Eigen::Matrix4f V = look_at(view.eye, view.target, view.up);
    const double f = (cs.height / 2.0) / std::tan(view.fovy / 2);
    // Should anything be in view? Any scene item whose centre projects inside the image.
    bool expect_visible = false;
    for (std::size_t i = 0; i < physics_items && !expect_visible; ++i) {
      const auto b = renderer->mesh_bounds(items[i].mesh);
      const Eigen::Vector4f c = V * items[i].model * b.center().homogeneous();
      if (c.z() >= 0) continue;
      const double u = cs.width / 2.0 + f * c.x() / -c.z(), vv = cs.height / 2.0 - f * c.y() / -c.z();
      expect_visible = u >= 0 && u < cs.width && vv >= 0 && vv < cs.height;
    }
    if (images.all_background) {
      if (expect_visible) {
        if (cam.blank == 0)
          warnings.push_back(fmt::format("camera '{}': frame {} at t = {:.3f} s is all background although objects should be in view", cs.name, cam.frames, t));
        ++cam.blank;
      } else {
        if (cam.empty == 0)
          warnings.push_back(fmt::format("camera '{}': frame {} at t = {:.3f} s shows nothing (no object in view)", cs.name, cam.frames, t));
        ++cam.empty;
      }
    }
    // Is the subject in view, and larger than a few pixels? Its bounding sphere projected.
    {
      Vec3 c;
      double r = 0;
      if (subject_sphere(cam, items, owner, c, r)) {
        const Eigen::Vector4f cc = V * Eigen::Vector4f(float(c.x()), float(c.y()), float(c.z()), 1.0f);
        const double z = -cc.z();
        const double u = cs.width / 2.0 + (z > 0 ? f * cc.x() / z : 0.0), vv = cs.height / 2.0 - (z > 0 ? f * cc.y() / z : 0.0);
        const double rp = z > 0 ? f * r / z : 0.0;
        const bool outside = z <= 0 || u + rp < 0 || u - rp >= cs.width || vv + rp < 0 || vv - rp >= cs.height;
        const std::string who = cam.has_target ? "body '" + cam.target.body + "'" : "the scene's bodies";
        if (outside) {
          if (cam.out_of_view == 0)
            warnings.push_back(fmt::format("camera '{}': frame {} at t = {:.3f} s: {} out of view", cs.name, cam.frames, t, who));
          ++cam.out_of_view;
        } else if (rp < kSmallSubjectPx) {
          if (cam.too_small == 0)
            warnings.push_back(fmt::format("camera '{}': frame {} at t = {:.3f} s: {} is {:.1f} px across (under {} px), {:.1f} m away",
                                           cs.name, cam.frames, t, who, 2 * rp, 2 * kSmallSubjectPx, z));
          ++cam.too_small;
        }
      }
    }
    // Text on the pixels: time, the scene's line, readouts.
    std::vector<std::string> text;
    if (cam.show_time) text.push_back(fmt::format("t = {:.2f} s", t));
    if (!cam.text.empty()) text.push_back(cam.text);
    auto show = [&](const std::string& key) {
      for (const auto& r : readouts[key]) {
        const double v = channel(lookup, r.channel, cs.overlays.loc_of(key), "overlay '" + key + "'");
        text.push_back(r.label + ": " + fmt::format(fmt::runtime(r.format), v) + r.unit);
      }
    };
    if (cam.show_particles) show("particles");
    if (cam.show_payload) show("payload");
    if (cam.show_fuel) show("fuel");
    const std::uint8_t white[3] = {240, 240, 240};
    const int px = 9 * cam.text_scale;
    int y = 4 * cam.text_scale;
    for (const auto& line : text) {
      font->draw(images.rgb, images.width, images.height, 4 * cam.text_scale, y, line, px, white);
      y += px + cam.text_scale;
    }
    cam.render_s += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();

    const std::string stem = fmt::format("{:06d}", cam.frames);
    PngImage img{images.width, images.height, 3, 8, std::move(images.rgb)};
    writer->submit(cam.dir + "/" + stem + ".png", std::move(img));
    if (cs.depth) {
      PngImage d{images.width, images.height, 1, 16, {}};
      d.data.resize(images.depth_mm.size() * 2);
      std::memcpy(d.data.data(), images.depth_mm.data(), d.data.size());
      writer->submit(cam.dir + "/depth_" + stem + ".png", std::move(d));
    }
    if (cs.segmentation) {
      PngImage s{images.width, images.height, 3, 8, std::move(images.seg_rgb)};
      writer->submit(cam.dir + "/seg_" + stem + ".png", std::move(s));
    }
    images.rgb.clear();
    images.seg_rgb.clear();
    ++cam.frames;
  }

  std::string encode_video(const Camera& cam, const std::string& file) {
    if (!on_path("ffmpeg"))
      return "camera '" + cam.spec.name + "': video asked for but ffmpeg is not on PATH (install the Debian package ffmpeg); frames are in " + cam.dir;
    if (cam.frames == 0) return "camera '" + cam.spec.name + "': no frames, no video";
    const double fps = 1.0 / cam.spec.period;
    const std::string cmd = fmt::format(
        "ffmpeg -hide_banner -loglevel error -nostdin -y -framerate {} -i {} -c:v libx264 -preset veryfast -crf 20 "
        "-pix_fmt yuv420p -vf 'pad=ceil(iw/2)*2:ceil(ih/2)*2' {} 2>&1",
        fps, shell_quote(cam.dir + "/%06d.png"), shell_quote(file));
    std::FILE* pipe = ::popen(cmd.c_str(), "r");
    if (!pipe) return "camera '" + cam.spec.name + "': cannot start ffmpeg";
    std::string output;
    char buf[512];
    while (std::fgets(buf, sizeof buf, pipe)) output += buf;
    const int rc = ::pclose(pipe);
    if (rc != 0) return "camera '" + cam.spec.name + "': ffmpeg failed: " + output;
    return "";
  }
};

FrameRecorder::FrameRecorder() : impl_(new Impl) {}
FrameRecorder::~FrameRecorder() = default;

FrameSinkFactory FrameRecorder::factory() {
  return [](const SceneSpec& spec, const std::string& out_dir) -> std::unique_ptr<FrameSink> {
    return create(spec, out_dir);
  };
}

// What create() and check() share: meshes loaded, cameras and overlays checked.
void FrameRecorder::prepare(Impl& I, const SceneSpec& spec) {
  I.spec = &spec;
  I.dt = spec.physics.dt;
  for (std::size_t b = 0; b < spec.bodies.size(); ++b) {
    const MultibodySpec& body = spec.bodies[b];
    I.body_names.push_back(body.name);
    for (const auto& g : body.base_visuals) I.add_visual(g, body.name, int(b), -1, false);
    for (std::size_t l = 0; l < body.links.size(); ++l)
      for (const auto& g : body.links[l].visuals) I.add_visual(g, body.name, int(b), int(l), false);
    I.add_collisions(body.base_collisions, body.base_visuals, body.name, int(b), -1);
    for (std::size_t l = 0; l < body.links.size(); ++l)
      I.add_collisions(body.links[l].collisions, body.links[l].visuals, body.name, int(b), int(l));
  }
  for (const auto& g : spec.statics) I.add_visual(g, "", -1, -1, true);
  for (const auto& g : spec.static_visuals) I.add_visual(g, "", -1, -1, true);
  I.collect_readouts(spec);
  if (!spec.cameras.empty()) I.font = Font::load();

  std::map<std::string, bool> names;
  for (const auto& cs : spec.cameras) {
    Camera cam;
    cam.spec = cs;
    if (cs.name.empty()) throw InputError(cs.loc, "camera", "a camera needs a name (its frames go to frames/<name>/)");
    if (names[cs.name]) throw InputError(cs.loc, "camera", "two cameras named '" + cs.name + "'");
    names[cs.name] = true;
    if (cs.width < 16 || cs.height < 16 || cs.width > 8192 || cs.height > 8192)
      throw InputError(cs.loc, "camera", fmt::format("size {}x{}: expected 16 to 8192 px a side", cs.width, cs.height));
    if (!(cs.period > 0)) throw InputError(cs.loc, "camera", "period must be > 0 s");
    try {
      cam.schedule = StepSchedule::period(cs.period, spec.physics.dt);
    } catch (const std::invalid_argument&) {
      throw InputError(cs.loc, "camera", fmt::format("period {} s is shorter than the time step dt = {} s", cs.period,
                                                     spec.physics.dt));
    }
    if (!(cs.fovy > 0 && cs.fovy < 3.1)) throw InputError(cs.loc, "camera", "fovy must be in (0, 3.1) rad");
    if (cs.mode != CameraSpec::Mode::Fixed) {
      if (cs.body.empty()) throw InputError(cs.loc, "camera", "look_at and follow cameras need a body");
      cam.target = parse_link(spec, cs.link.empty() ? cs.body : cs.body + "/" + cs.link, cs.loc, "camera");
      cam.has_target = true;
    }
    I.parse_overlays(cam);
    I.cameras.push_back(std::move(cam));
  }
  I.spec = nullptr;
}

FrameCheck FrameRecorder::checker() {
  return [](const SceneSpec& spec, const std::function<bool(const std::string&)>& has_channel) {
    Impl I;
    prepare(I, spec);
    for (const auto& cam : I.cameras) {
      for (const auto& t : cam.trails)
        for (const auto& c : t.channels)
          if (!has_channel(c))
            throw InputError(t.loc, "camera", "trail '" + t.name + "': channel '" + c + "' is not in the log");
      for (const auto& a : cam.arrows)
        for (const auto& c : a.channels)
          if (!has_channel(c))
            throw InputError(a.loc, "camera", "arrow '" + a.name + "': channel '" + c + "' is not in the log");
      // The readouts of the overlays shown (payload, particles, fuel): their channels come
      // from the scene's elements, which a plant that is not the one they sit on lacks.
      for (const auto& [key, shown] : {std::pair<const char*, bool>{"particles", cam.show_particles},
                                       {"payload", cam.show_payload}, {"fuel", cam.show_fuel}}) {
        if (!shown) continue;
        for (const auto& r : I.readouts[key])
          if (!has_channel(r.channel))
            throw InputError(cam.spec.overlays.loc_of(key), "camera",
                             std::string("overlay '") + key + "': channel '" + r.channel + "' is not in the log");
      }
    }
  };
}

std::unique_ptr<FrameRecorder> FrameRecorder::create(const SceneSpec& spec, const std::string& out_dir) {
  std::unique_ptr<FrameRecorder> r(new FrameRecorder());
  Impl& I = *r->impl_;
  I.out_dir = out_dir;
  prepare(I, spec);
  if (I.cameras.empty()) return r;

  int videos = 0;
  for (const auto& c : I.cameras) videos += c.spec.video ? 1 : 0;
  for (auto& c : I.cameras) {
    c.dir = (fs::path(out_dir) / "frames" / c.spec.name).string();
    std::error_code ec;
    fs::create_directories(c.dir, ec);
    if (ec) throw IoError("cannot create '" + c.dir + "': " + ec.message());
    if (c.spec.video) c.video = videos > 1 ? "video_" + c.spec.name + ".mp4" : "video.mp4";
  }
  I.gl = GlContext::create();
  I.gl_desc = I.gl->description();
  I.renderer = std::make_unique<Renderer>();
  for (const auto& m : I.cpu_meshes) {
    I.gpu_mesh.push_back(I.renderer->upload(m));
    const Eigen::Vector3f c = m.bounds().center();
    float r = 0.0f;
    for (const auto& p : m.positions) r = std::max(r, (p - c).norm());
    I.mesh_sphere.emplace_back(c, r);
  }
  {
    TriMesh shaft = make_cylinder(1.0f, 1.0f, 12);
    I.arrow_shaft = I.renderer->upload(shaft);
    I.arrow_head = I.renderer->upload(make_cone(1.0f, 1.0f, 16));
    I.unit_cone = I.renderer->upload(make_cone(1.0f, 1.0f, 20));
  }
  I.writer = std::make_unique<PngWriterQueue>(6, 1);
  return r;
}

bool FrameRecorder::active() const { return !impl_->cameras.empty(); }

const std::string& FrameRecorder::gl_description() const { return impl_->gl_desc; }

long FrameRecorder::next_frame_step() const {
  long k = std::numeric_limits<long>::max();
  for (const auto& c : impl_->cameras) k = std::min(k, c.schedule.step_of(c.next_frame));
  return k;
}

void FrameRecorder::capture(double t, const std::vector<LinkPose>& poses, const Drawables& drawables,
                            const ChannelLookup& lookup) {
  Impl& I = *impl_;
  if (I.cameras.empty()) return;
  const long k = std::lround(t / I.dt);  // t is a step's time, k dt
  bool any = false;
  for (const auto& c : I.cameras) any = any || k >= c.schedule.step_of(c.next_frame);
  if (!any) return;
  I.pose_map.clear();
  for (const auto& p : poses) I.pose_map[{p.body, p.link}] = p.world_T_link;
  I.com_map.clear();
  for (const auto& b : drawables.bodies) I.com_map[b.name] = b.com;
  I.drawables = &drawables;
  I.gl->make_current();
  for (auto& c : I.cameras) {
    if (k < c.schedule.step_of(c.next_frame)) continue;
    I.render_camera(c, t, lookup);
    c.next_frame = c.schedule.last_event(k) + 1;
  }
  I.drawables = nullptr;
}

nlohmann::json FrameRecorder::finish() {
  Impl& I = *impl_;
  nlohmann::json out;
  out["gl"] = I.gl_desc;
  out["cameras"] = nlohmann::json::object();
  if (I.writer) {
    I.writer->wait_idle();
    for (auto& e : I.writer->take_errors()) I.write_errors.push_back(e);
  }
  for (const auto& c : I.cameras) {
    nlohmann::json j;
    j["frames"] = c.frames;
    j["fps"] = 1.0 / c.spec.period;
    j["width"] = c.spec.width;
    j["height"] = c.spec.height;
    j["dir"] = (fs::path("frames") / c.spec.name).string();
    j["blank_frames"] = c.blank;
    j["empty_frames"] = c.empty;
    j["subject_out_of_view"] = c.out_of_view;
    j["subject_too_small"] = c.too_small;
    j["render_ms"] = c.frames ? 1e3 * c.render_s / double(c.frames) : 0.0;
    j["video"] = nullptr;
    if (c.spec.video) {
      const std::string file = (fs::path(I.out_dir) / c.video).string();
      const std::string err = I.encode_video(c, file);
      if (err.empty()) j["video"] = c.video;
      else I.warnings.push_back(err);
    }
    if (c.blank > 0)
      I.warnings.push_back(fmt::format("camera '{}': {} of {} frames are all background although objects should be in view",
                                       c.spec.name, c.blank, c.frames));
    if (c.out_of_view > 0)
      I.warnings.push_back(fmt::format("camera '{}': the subject is out of view in {} of {} frames", c.spec.name,
                                       c.out_of_view, c.frames));
    if (c.too_small > 0)
      I.warnings.push_back(fmt::format("camera '{}': the subject is under {} px across in {} of {} frames", c.spec.name,
                                       2 * kSmallSubjectPx, c.too_small, c.frames));
    out["cameras"][c.spec.name] = j;
  }
  nlohmann::json seg = nlohmann::json::object();
  for (std::size_t b = 0; b < I.body_names.size(); ++b) {
    unsigned char c[3];
    segmentation_color(int(b), c);
    seg[I.body_names[b]] = {c[0], c[1], c[2]};
  }
  for (const auto& [name, index] : I.drawable_seg) {
    unsigned char c[3];
    segmentation_color(index, c);
    seg[name] = {c[0], c[1], c[2]};
  }
  out["segmentation"] = seg;
  out["warnings"] = I.warnings;
  out["errors"] = I.write_errors;
  return out;
}

std::string FrameRecorder::write_error() const {
  Impl& I = *impl_;
  if (I.writer)
    for (auto& e : I.writer->take_errors()) I.write_errors.push_back(e);
  return I.write_errors.empty() ? std::string() : "frames: " + I.write_errors.front();
}

}  // namespace tvsim
