// Helpers of the render tests: fresh output folders, one-camera scenes, one frame through
// the FrameRecorder, pixel counts and the pinhole projection of renderer.h.
#pragma once

#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "engine/render/png_io.h"
#include "engine/render/recorder.h"
#include "engine/render/renderer.h"

namespace tvsim::render_test {

inline std::string fresh_dir(const std::string& name) {
  namespace fs = std::filesystem;
  const fs::path d = fs::path(::testing::TempDir()) / ("tvsim_render_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  return d.string();
}

// A camera without text or shadows (pixels measured are the scene's), black background.
inline CameraSpec plain_camera(int w, int h, const Vec3& eye, const Vec3& target) {
  CameraSpec c;
  c.name = "cam";
  c.width = w;
  c.height = h;
  c.fovy = 0.8;
  c.eye = eye;
  c.target = target;
  c.background = Vec4(0, 0, 0, 1);
  c.overlays.set("time", {"false", {}});
  c.overlays.set("shadows", {"false", {}});
  return c;
}

struct Frame {
  PngImage rgb, seg;
  nlohmann::json summary;
};

// One frame at t = 0 of every camera's first camera, with what the physics holds.
inline Frame render_frame(const SceneSpec& s, const std::vector<LinkPose>& poses, const Drawables& d,
                          const std::string& dir, const ChannelLookup& lookup = {}) {
  auto rec = FrameRecorder::create(s, dir);
  rec->capture(0.0, poses, d, lookup);
  Frame f;
  f.summary = rec->finish();
  const std::string base = dir + "/frames/" + s.cameras[0].name + "/";
  f.rgb = read_png(base + "000000.png");
  if (s.cameras[0].segmentation) f.seg = read_png(base + "seg_000000.png");
  return f;
}

inline const std::uint8_t* px(const PngImage& img, int x, int y) {
  return img.data.data() + (std::size_t(y) * std::size_t(img.width) + std::size_t(x)) * std::size_t(img.channels);
}

// Pixels for which pred(r, g, b) holds.
inline long count_if(const PngImage& img, const std::function<bool(int, int, int)>& pred) {
  long n = 0;
  for (int y = 0; y < img.height; ++y)
    for (int x = 0; x < img.width; ++x) {
      const std::uint8_t* p = px(img, x, y);
      if (pred(p[0], p[1], p[2])) ++n;
    }
  return n;
}

// Pixels of exactly this segmentation colour.
inline long count_colour(const PngImage& img, const std::vector<int>& rgb) {
  return count_if(img, [&](int r, int g, int b) { return r == rgb[0] && g == rgb[1] && b == rgb[2]; });
}

// Pixel of a world point for a camera (the pinhole model of renderer.h).
inline Eigen::Vector2d project(const Vec3& eye, const Vec3& target, const Vec3& up, double fovy, int w, int h,
                               const Vec3& p) {
  const Eigen::Matrix4f V = look_at(eye, target, up);
  const Eigen::Vector4f q = V * p.cast<float>().homogeneous();
  const double f = (h / 2.0) / std::tan(fovy / 2);
  return {w / 2.0 + f * q.x() / -q.z(), h / 2.0 - f * q.y() / -q.z()};
}
inline Eigen::Vector2d project(const CameraSpec& c, const Vec3& p) {
  return project(c.eye, c.target, c.up, c.fovy, c.width, c.height, p);
}

inline bool bluish(int r, int g, int b) { return b > 60 && b > r + 30 && b > g + 10; }
inline bool orange(int r, int g, int b) { return r > 60 && g < 0.7 * r && g > b + 10; }

}  // namespace tvsim::render_test
