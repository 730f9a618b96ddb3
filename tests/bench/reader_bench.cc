// The XML reader on elements with many attributes. The parser looks every new attribute up
// among the element's earlier ones (k^2/2 comparisons for k attributes), so engine/xml
// bounds the attributes of one element (xml::kMaxAttributes) and refuses a longer start tag
// in its linear pre-scan, before the parser runs (a controller with 20 000 attributes took
// seconds to read). Then:
//   - BM_XmlWideElements: M elements, each with the most attributes allowed: the time per
//     attribute stays constant as M grows (Complexity reports O(N) in the attributes).
//   - BM_XmlRefusesHugeElement: an element with N > kMaxAttributes attributes is refused
//     in time linear in N (20 000 and 40 000).
//   - BM_SceneAttributes: a scene whose controller has the most parameters allowed, through
//     the scene reader.
//   - BM_XmlRefusesDeepNesting: 10 000 nested elements, refused at the 91st (xml::kMaxDepth)
//     by the pre-scan (tinyxml2 and the tree are recursive).
//   - BM_XmlShippedFile: files as they come, the default scene and an imported URDF.
//
//   build/tests/bench/tvsim_bench --benchmark_filter='Xml|SceneAttributes'
#include <fstream>
#include <sstream>
#include <string>

#include <benchmark/benchmark.h>

#include "engine/scene/load.h"
#include "engine/xml/document.h"
#include "tvsim/error.h"

namespace {

std::string scene_with_attributes(int n) {
  std::string text = "<tvsim>\n<physics dt=\"0.001\" duration=\"0.01\" plant=\"analytic\"/>\n"
                     "<analytic model=\"single_link\" name=\"arm\"/>\n<controller name=\"ctl\" type=\"pd\" body=\"arm\"";
  for (int i = 0; i < n; ++i) text += "\n p" + std::to_string(i) + "=\"" + std::to_string(i) + "\"";
  return text + "/>\n</tvsim>\n";
}

std::string wide_elements(int m, int k) {
  std::string text = "<doc>\n";
  for (int e = 0; e < m; ++e) {
    text += "<e";
    for (int i = 0; i < k; ++i) text += " attribute" + std::to_string(i) + "=\"" + std::to_string(i) + "\"";
    text += "/>\n";
  }
  return text + "</doc>\n";
}

void BM_XmlWideElements(benchmark::State& state) {
  const int m = int(state.range(0)), k = int(tvsim::xml::kMaxAttributes);
  const std::string text = wide_elements(m, k);
  for (auto _ : state) {
    auto doc = tvsim::xml::Document::parse(text, "bench.xml");
    benchmark::DoNotOptimize(doc.root().elements().size());
  }
  state.SetComplexityN(std::int64_t(m) * k);
  state.counters["attributes"] = double(m) * k;
}
BENCHMARK(BM_XmlWideElements)->Arg(16)->Arg(64)->Arg(256)->Unit(benchmark::kMillisecond)->Complexity();

void BM_XmlRefusesHugeElement(benchmark::State& state) {
  const std::string text = scene_with_attributes(int(state.range(0)));
  for (auto _ : state) {
    try {
      (void)tvsim::xml::Document::parse(text, "bench.xml");
      state.SkipWithError("an element over the bound was accepted");
    } catch (const tvsim::InputError& e) {
      benchmark::DoNotOptimize(e.what());
    }
  }
  state.SetComplexityN(state.range(0));
}
BENCHMARK(BM_XmlRefusesHugeElement)->Arg(20000)->Arg(40000)->Unit(benchmark::kMicrosecond)->Complexity();

void BM_XmlRefusesDeepNesting(benchmark::State& state) {
  std::string text;
  for (int i = 0; i < 10000; ++i) text += "<e>";
  for (int i = 0; i < 10000; ++i) text += "</e>";
  for (auto _ : state) {
    try {
      (void)tvsim::xml::Document::parse(text, "bench.xml");
      state.SkipWithError("nesting over the bound was accepted");
    } catch (const tvsim::InputError& e) {
      benchmark::DoNotOptimize(e.what());
    }
  }
}
BENCHMARK(BM_XmlRefusesDeepNesting)->Unit(benchmark::kMicrosecond);

void BM_XmlShippedFile(benchmark::State& state, const char* rel) {
  std::ifstream in(std::string(TVSIM_SOURCE_DIR) + "/" + rel, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  const std::string text = ss.str();
  for (auto _ : state) {
    auto doc = tvsim::xml::Document::parse(text, rel);
    benchmark::DoNotOptimize(doc.root().elements().size());
  }
  state.SetBytesProcessed(std::int64_t(state.iterations()) * std::int64_t(text.size()));
}
BENCHMARK_CAPTURE(BM_XmlShippedFile, spacecraft_slosh, "scenes/spacecraft_slosh.xml")->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_XmlShippedFile, tree_urdf, "tests/import/models/tree.urdf")->Unit(benchmark::kMicrosecond);

void BM_SceneAttributes(benchmark::State& state) {
  const std::string text = scene_with_attributes(int(state.range(0)));
  for (auto _ : state) {
    tvsim::SceneSpec spec = tvsim::parse_scene_string(text, "bench.xml");
    benchmark::DoNotOptimize(spec.controllers.front().params.values().size());
  }
}
BENCHMARK(BM_SceneAttributes)->Arg(int(tvsim::xml::kMaxAttributes) - 3)->Unit(benchmark::kMillisecond);

}  // namespace
