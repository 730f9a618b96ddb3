// libFuzzer target: the scene reader on arbitrary text. Bad input must be an InputError
// (file:line); anything else (a crash, a sanitizer report, another exception) is a bug.
#include <cstddef>
#include <cstdint>
#include <string>

#include "tvsim/error.h"
#include "engine/scene/load.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  std::string text(reinterpret_cast<const char*>(data), size);
  tvsim::LoadOptions opt;
  // Includes and meshes may only come from a directory that does not exist, so the
  // fuzzer never reads the machine's files.
  opt.allowed_roots.push_back("/nonexistent-tvsim-fuzz-root");
  try {
    tvsim::SceneSpec spec = tvsim::parse_scene_string(text, "/nonexistent-tvsim-fuzz-root/fuzz.xml", opt);
    (void)tvsim::scene_hash(spec);
  } catch (const tvsim::InputError& e) {
    (void)e.what();
  }
  return 0;
}
