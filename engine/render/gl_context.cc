#include "engine/render/gl_context.h"

#include <malloc.h>

#include <stdexcept>

#include <GL/osmesa.h>

namespace tvsim {

namespace {
constexpr int kBufferSize = 16;  // [px] the context's own framebuffer; frames go to FBOs

void raise_malloc_thresholds() {
  static bool done = false;
  if (done) return;
  done = true;
  mallopt(M_TRIM_THRESHOLD, 512 * 1024 * 1024);
  mallopt(M_MMAP_THRESHOLD, 64 * 1024 * 1024);
}
}  // namespace

std::unique_ptr<GlContext> GlContext::create() {
  raise_malloc_thresholds();
  std::unique_ptr<GlContext> c(new GlContext());
  const int compat[] = {OSMESA_FORMAT, OSMESA_RGBA, OSMESA_DEPTH_BITS, 24, OSMESA_STENCIL_BITS, 0,
                        OSMESA_PROFILE, OSMESA_COMPAT_PROFILE, OSMESA_CONTEXT_MAJOR_VERSION, 4,
                        OSMESA_CONTEXT_MINOR_VERSION, 5, 0};
  const int core[] = {OSMESA_FORMAT, OSMESA_RGBA, OSMESA_DEPTH_BITS, 24, OSMESA_PROFILE, OSMESA_CORE_PROFILE,
                      OSMESA_CONTEXT_MAJOR_VERSION, 3, OSMESA_CONTEXT_MINOR_VERSION, 3, 0};
  OSMesaContext ctx = OSMesaCreateContextAttribs(compat, nullptr);
  if (!ctx) ctx = OSMesaCreateContextAttribs(core, nullptr);
  if (!ctx) throw std::runtime_error("OSMesa: cannot create an OpenGL 4.5 or 3.3 context");
  c->ctx_ = ctx;
  c->buffer_.assign(kBufferSize * kBufferSize * 4, 0);
  c->make_current();
  const auto str = [](GLenum e) {
    const GLubyte* s = glGetString(e);
    return s ? std::string(reinterpret_cast<const char*>(s)) : std::string("?");
  };
  c->description_ = str(GL_VERSION) + ", " + str(GL_RENDERER);
  return c;
}

GlContext::~GlContext() {
  if (ctx_) OSMesaDestroyContext(static_cast<OSMesaContext>(ctx_));
}

void GlContext::make_current() {
  if (!OSMesaMakeCurrent(static_cast<OSMesaContext>(ctx_), buffer_.data(), GL_UNSIGNED_BYTE, kBufferSize, kBufferSize))
    throw std::runtime_error("OSMesa: cannot make the context current");
}

}  // namespace tvsim
