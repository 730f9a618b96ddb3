// An offscreen OpenGL context from OSMesa (Mesa's llvmpipe on a machine without a GPU).
// The renderer draws into its own framebuffer objects, so the context's own buffer is tiny.
#pragma once

#include <memory>
#include <string>
#include <vector>

namespace tvsim {

class GlContext {
 public:
  // A GL 4.5 compatibility-profile context (what Debian's OSMesa gives: llvmpipe, GLSL 4.50),
  // falling back to 3.3 core. Also raises glibc's heap trim and mmap thresholds: llvmpipe
  // allocates and frees large buffers every frame, and returning them to the system each
  // time makes rendering 2.5-3x slower. Throws std::runtime_error when no context can be made.
  static std::unique_ptr<GlContext> create();
  ~GlContext();
  GlContext(const GlContext&) = delete;
  GlContext& operator=(const GlContext&) = delete;

  void make_current();
  const std::string& description() const { return description_; }  // "4.5 (Compatibility Profile) Mesa 22.3.6, llvmpipe (...)"

 private:
  GlContext() = default;
  void* ctx_ = nullptr;  // OSMesaContext
  std::vector<unsigned char> buffer_;
  std::string description_;
};

}  // namespace tvsim
