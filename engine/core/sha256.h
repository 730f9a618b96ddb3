// SHA-256 (FIPS 180-4): the hashes of the files a run read (scenes, models, meshes) and of
// scenes in manifests. Small, dependency-free.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <string_view>

namespace tvsim {

class Sha256 {
 public:
  Sha256();
  void update(std::string_view bytes);
  std::array<std::uint8_t, 32> digest();  // finishes the hash; call once
  std::string hex_digest();               // digest() as 64 lower-case hex digits

 private:
  void block(const std::uint8_t* p);
  std::array<std::uint32_t, 8> h_;
  std::array<std::uint8_t, 64> buf_{};
  std::size_t used_ = 0;       // bytes in buf_
  std::uint64_t length_ = 0;   // bytes hashed so far
};

std::string sha256_hex(std::string_view bytes);

}  // namespace tvsim
