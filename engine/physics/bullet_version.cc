#include "engine/physics/bullet_version.h"

#include <LinearMath/btScalar.h>

#include <fmt/format.h>

namespace tvsim {

std::string bullet_version() {
  int v = btGetVersion();
  const char* precision = sizeof(btScalar) == sizeof(double) ? "double" : "single";
  return fmt::format("{}.{:02d} ({} precision)", v / 100, v % 100, precision);
}

}  // namespace tvsim
