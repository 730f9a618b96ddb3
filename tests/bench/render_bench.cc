// Frames per second of the offscreen renderer for the spacecraft scene (assets/meshes/
// spacecraft.obj, 3.1k triangles, shadows, 4x MSAA): render only (pixels read back), and
// render plus PNG files (encoded on the writer thread, all written before the clock stops).
//
// The cost of particles (BM_Particles): the pouring arm's frame (ground, arm, the box's
// collision walls, 640 x 480, shadows, 4x MSAA) with 0, 200 and 10,000 particles drawn,
// through the FrameRecorder as in a run. The three are rendered in turn inside one
// benchmark, so the ratios against the empty scene come from the same minutes of this
// shared machine:
//   build/tests/bench/tvsim_bench --benchmark_filter=Particles
#include <time.h>

#include <cmath>
#include <filesystem>
#include <memory>
#include <utility>
#include <string>

#include <benchmark/benchmark.h>

#include "engine/render/gl_context.h"
#include "engine/render/mesh.h"
#include "engine/render/recorder.h"
#include "engine/render/renderer.h"

namespace {

using namespace tvsim;

// CPU time of the whole process (llvmpipe's threads and the PNG writer included) [s]: on
// a shared machine wall-clock rates depend on the load, CPU time per frame much less.
double process_cpu_s() {
  timespec ts{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return double(ts.tv_sec) + 1e-9 * double(ts.tv_nsec);
}

// The source tree from this file's path (tests/bench/render_bench.cc).
const std::string kCraft =
    (std::filesystem::path(__FILE__).parent_path().parent_path().parent_path() / "assets/meshes/spacecraft.obj").string();

SceneSpec craft_scene(int w, int h) {
  SceneSpec s;
  MultibodySpec b;
  b.name = "craft";
  b.fixed_base = false;
  GeometrySpec g;
  g.kind = GeometrySpec::Kind::Mesh;
  g.mesh = kCraft;
  b.base_visuals.push_back(g);
  s.bodies.push_back(b);
  CameraSpec c;
  c.name = "main";
  c.mode = CameraSpec::Mode::LookAt;
  c.body = "craft";
  c.eye = Vec3(7, -7, 4);
  c.width = w;
  c.height = h;
  c.period = 0.05;
  c.overlays.set("axes", {"craft", {}});
  s.cameras.push_back(c);
  return s;
}

Pose craft_pose(int i) {
  Pose p;
  p.q = Quat(Eigen::AngleAxisd(0.02 * i, Vec3(0.3, 0.5, 1.0).normalized()));
  return p;
}

void BM_RenderOnly(benchmark::State& state) {
  const int w = int(state.range(0)), h = int(state.range(1));
  auto gl = GlContext::create();
  Renderer r;
  const int mesh = r.upload(load_mesh_file(kCraft));
  ViewSpec view;
  view.width = w;
  view.height = h;
  view.eye = Eigen::Vector3d(7, -7, 4);
  FrameImages out;
  std::vector<DrawItem> items(1);
  items[0].mesh = mesh;
  items[0].vertex_colors = true;
  int i = 0;
  const double cpu0 = process_cpu_s();
  for (auto _ : state) {
    Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
    m.block<3, 3>(0, 0) = craft_pose(i++).q.toRotationMatrix();
    items[0].model = m.cast<float>();
    r.render(view, items, {}, false, false, out);
    benchmark::DoNotOptimize(out.rgb.data());
  }
  state.counters["fps"] = benchmark::Counter(double(state.iterations()), benchmark::Counter::kIsRate);
  state.counters["cpu_ms_per_frame"] = 1e3 * (process_cpu_s() - cpu0) / double(state.iterations());
  state.SetLabel(gl->description());
}
BENCHMARK(BM_RenderOnly)->Args({640, 480})->Args({1280, 720})->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_RenderAndPng(benchmark::State& state) {
  const int w = int(state.range(0)), h = int(state.range(1));
  const std::string dir = (std::filesystem::temp_directory_path() / "tvsim_render_bench").string();
  std::filesystem::remove_all(dir);
  const SceneSpec spec = craft_scene(w, h);
  auto rec = FrameRecorder::create(spec, dir);
  std::vector<LinkPose> poses(1);
  poses[0].body = "craft";
  int i = 0;
  const double cpu0 = process_cpu_s();
  for (auto _ : state) {
    poses[0].world_T_link = craft_pose(i);
    rec->capture(0.05 * i, poses, {});
    ++i;
  }
  const auto summary = rec->finish();  // the last PNGs are written inside the timing
  state.counters["fps"] = benchmark::Counter(double(state.iterations()), benchmark::Counter::kIsRate);
  state.counters["cpu_ms_per_frame"] = 1e3 * (process_cpu_s() - cpu0) / double(state.iterations());
  state.counters["blank"] = summary["cameras"]["main"]["blank_frames"].get<double>();
  std::filesystem::remove_all(dir);
}
BENCHMARK(BM_RenderAndPng)->Args({640, 480})->Args({1280, 720})->Unit(benchmark::kMillisecond)->UseRealTime();

// The arm of scenes/pouring_particles.xml, its box's walls as collision shapes only.
SceneSpec arm_scene() {
  SceneSpec s;
  GeometrySpec ground;
  ground.kind = GeometrySpec::Kind::Plane;
  s.statics.push_back(ground);
  MultibodySpec arm;
  arm.name = "arm";
  LinkSpec l1, l2;
  l1.name = "l1";
  l2.name = "l2";
  l2.parent = 0;
  GeometrySpec bar;
  bar.kind = GeometrySpec::Kind::Box;
  bar.size = Vec3(0.6, 0.05, 0.05);
  bar.origin.p = Vec3(0.3, 0, 0);
  l1.visuals.push_back(bar);
  bar.size = Vec3(0.5, 0.04, 0.04);
  bar.origin.p = Vec3(0.25, 0, 0);
  l2.visuals.push_back(bar);
  for (const auto& [size, pos] : {std::pair{Vec3(0.12, 0.12, 0.01), Vec3(0.5, 0, -0.005)},
                                  {Vec3(0.01, 0.12, 0.13), Vec3(0.555, 0, 0.06)},
                                  {Vec3(0.01, 0.12, 0.13), Vec3(0.445, 0, 0.06)},
                                  {Vec3(0.1, 0.01, 0.13), Vec3(0.5, 0.055, 0.06)},
                                  {Vec3(0.1, 0.01, 0.13), Vec3(0.5, -0.055, 0.06)}}) {
    GeometrySpec wall;
    wall.kind = GeometrySpec::Kind::Box;
    wall.size = size;
    wall.origin.p = pos;
    l2.collisions.push_back(wall);
  }
  arm.links = {l1, l2};
  s.bodies.push_back(arm);
  CameraSpec c;
  c.name = "side";
  c.eye = Vec3(0.8, -2.1, 0.95);
  c.target = Vec3(0.8, 0, 0.85);
  c.width = 640;
  c.height = 480;
  c.period = 0.1;
  s.cameras.push_back(c);
  return s;
}

std::vector<LinkPose> arm_poses() {
  std::vector<LinkPose> p(3);
  for (auto& l : p) l.body = "arm";
  p[0].link = -1;
  p[0].world_T_link.p = Vec3(0, 0, 1);
  p[1].link = 0;
  p[1].world_T_link.p = Vec3(0, 0, 1);
  p[1].world_T_link.q = Quat(Eigen::AngleAxisd(0.785, Vec3(0, -1, 0)));
  p[2].link = 1;
  p[2].world_T_link.p = Vec3(0.424, 0, 1.424);
  p[2].world_T_link.q = Quat(Eigen::AngleAxisd(-0.3, Vec3(0, -1, 0)));
  return p;
}

// n particles of 8 mm: up to 200 in the box, the rest in a heap on the ground below it.
Drawables particles(int n) {
  Drawables d;
  Drawables::Spheres s;
  s.name = "arm.water";
  s.radius = 0.008;
  const double a = 2.05 * s.radius;
  for (int i = 0; i < n; ++i) {
    if (i < 200) {
      const int ix = i % 6, iy = (i / 6) % 6, iz = i / 36;
      s.centers.emplace_back(0.9 + (ix - 2.5) * a, (iy - 2.5) * a, 1.25 + s.radius + iz * a);
    } else {
      const int k = i - 200, ix = k % 25, iy = (k / 25) % 20, iz = k / 500;
      s.centers.emplace_back(0.7 + (ix - 12) * a, (iy - 10) * a, s.radius + iz * a);
    }
  }
  d.spheres.push_back(s);
  return d;
}

void BM_Particles(benchmark::State& state) {
  const std::string dir = (std::filesystem::temp_directory_path() / "tvsim_render_bench_particles").string();
  const int counts[3] = {0, 200, 10000};
  std::unique_ptr<FrameRecorder> rec[3];
  Drawables held[3];
  for (int k = 0; k < 3; ++k) {
    std::filesystem::remove_all(dir + std::to_string(k));
    rec[k] = FrameRecorder::create(arm_scene(), dir + std::to_string(k));
    held[k] = particles(counts[k]);
  }
  const std::vector<LinkPose> poses = arm_poses();
  double cpu[3] = {0, 0, 0};
  long frames = 0;
  for (auto _ : state) {
    for (int k = 0; k < 3; ++k) {
      const double c0 = process_cpu_s();
      rec[k]->capture(0.1 * double(frames), poses, held[k], {});
      cpu[k] += process_cpu_s() - c0;
    }
    ++frames;
  }
  double render_ms[3];
  for (int k = 0; k < 3; ++k) {
    const auto j = rec[k]->finish();
    render_ms[k] = j["cameras"]["side"]["render_ms"].get<double>();
    std::filesystem::remove_all(dir + std::to_string(k));
  }
  // Wall time of rendering a frame (recorder's own clock, PNG encoding excluded), and CPU
  // time of the process around each capture (llvmpipe's threads included).
  state.counters["ms_0"] = render_ms[0];
  state.counters["ms_200"] = render_ms[1];
  state.counters["ms_10000"] = render_ms[2];
  state.counters["fps_0"] = 1e3 / render_ms[0];
  state.counters["fps_200"] = 1e3 / render_ms[1];
  state.counters["fps_10000"] = 1e3 / render_ms[2];
  state.counters["ratio_200"] = render_ms[1] / render_ms[0];
  state.counters["ratio_10000"] = render_ms[2] / render_ms[0];
  state.counters["cpu_ratio_200"] = cpu[1] / cpu[0];
  state.counters["cpu_ms_0"] = 1e3 * cpu[0] / double(frames);
  state.counters["cpu_ms_200"] = 1e3 * cpu[1] / double(frames);
  state.counters["cpu_ms_10000"] = 1e3 * cpu[2] / double(frames);
  state.counters["cpu_ratio_10000"] = cpu[2] / cpu[0];
}
BENCHMARK(BM_Particles)->Iterations(20)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace

// tests/bench/CMakeLists.txt links benchmark::benchmark without benchmark_main; this main
// is weak so that one strong main elsewhere in tvsim_bench (or benchmark_main) wins.
__attribute__((weak)) int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
