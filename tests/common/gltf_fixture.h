// The glTF fixture with its buffer moved out: tests of file access need a .gltf whose
// buffer is a separate file at a path of their choosing. tetra.gltf embeds its buffer as a
// base64 data URI; this decodes it, so a test can write the bytes wherever it likes and
// splice the new URI between `open` and `close` (the quotes around the old one).
#pragma once

#include <stdexcept>
#include <string>

namespace tvsim::test {

struct GltfFixture {
  std::string gltf;       // the fixture's text
  std::size_t open = 0;   // the opening quote of the buffer's uri value
  std::size_t close = 0;  // its closing quote
  std::string bin;        // the buffer's bytes
  // The glTF with `uri` in place of the data URI.
  std::string with_uri(const std::string& uri) const { return gltf.substr(0, open + 1) + uri + gltf.substr(close); }
};

inline GltfFixture split_gltf_buffer(const std::string& gltf) {
  GltfFixture f;
  f.gltf = gltf;
  const auto uri = gltf.find("\"uri\"");
  if (uri == std::string::npos) throw std::runtime_error("glTF fixture without a buffer uri");
  f.open = gltf.find('"', gltf.find(':', uri));
  f.close = gltf.find('"', f.open + 1);
  const std::string data = gltf.substr(f.open + 1, f.close - f.open - 1);
  const std::string b64 = data.substr(data.find(',') + 1);
  const std::string chars = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  int val = 0, bits = -8;
  for (char c : b64) {
    if (c == '=') break;
    val = (val << 6) + int(chars.find(c));
    bits += 6;
    if (bits >= 0) {
      f.bin.push_back(char((val >> bits) & 0xFF));
      bits -= 8;
    }
  }
  return f;
}

}  // namespace tvsim::test
