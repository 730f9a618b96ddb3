// The scene reader on elements with many attributes: the time to read a controller with
// N attributes (a parameter each). Linear in N: 40 000 take twice as long as 20 000 (the
// reader looked every attribute up among the earlier ones, as tinyxml2 does, and took
// seconds for 20 000).
//
//   build/tests/bench/tvsim_bench --benchmark_filter=SceneAttributes
#include <string>

#include <benchmark/benchmark.h>

#include "engine/scene/load.h"

namespace {

std::string scene_with_attributes(int n) {
  std::string text = "<tvsim>\n<physics dt=\"0.001\" duration=\"0.01\" plant=\"analytic\"/>\n"
                     "<analytic model=\"single_link\" name=\"arm\"/>\n<controller name=\"ctl\" type=\"pd\" body=\"arm\"";
  for (int i = 0; i < n; ++i) text += "\n p" + std::to_string(i) + "=\"" + std::to_string(i) + "\"";
  return text + "/>\n</tvsim>\n";
}

void BM_SceneAttributes(benchmark::State& state) {
  const std::string text = scene_with_attributes(int(state.range(0)));
  for (auto _ : state) {
    tvsim::SceneSpec spec = tvsim::parse_scene_string(text, "bench.xml");
    benchmark::DoNotOptimize(spec.controllers.front().params.values().size());
  }
  state.SetComplexityN(state.range(0));
}
BENCHMARK(BM_SceneAttributes)->Arg(5000)->Arg(20000)->Arg(40000)->Unit(benchmark::kMillisecond)->Complexity();

}  // namespace
