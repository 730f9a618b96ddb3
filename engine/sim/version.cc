#include "engine/sim/version.h"

#ifndef TVSIM_VERSION
#define TVSIM_VERSION "0.0.0"
#endif
#ifndef TVSIM_BUILD_TYPE
#define TVSIM_BUILD_TYPE "unknown"
#endif

namespace tvsim {

std::string tvsim_version() { return TVSIM_VERSION; }

std::string compiler_version() {
#if defined(__clang__)
  return std::string("clang ") + __clang_version__;
#elif defined(__GNUC__)
  return std::string("gcc ") + __VERSION__;
#else
  return "unknown";
#endif
}

#if defined(__has_feature)
#if __has_feature(address_sanitizer)
#define TVSIM_ASAN_BUILD 1  // clang's way of saying it
#endif
#endif

std::string build_type() {
#if defined(__SANITIZE_ADDRESS__) || defined(TVSIM_ASAN_BUILD)
  return std::string(TVSIM_BUILD_TYPE) + "+asan";
#else
  return TVSIM_BUILD_TYPE;
#endif
}

}  // namespace tvsim
