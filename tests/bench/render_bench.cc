// Frames per second of the offscreen renderer for the spacecraft scene (assets/meshes/
// spacecraft.obj, 3.1k triangles, shadows, 4x MSAA): render only (pixels read back), and
// render plus PNG files (encoded on the writer thread, all written before the clock stops).
#include <time.h>

#include <cmath>
#include <filesystem>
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
