// Message text for the built-in controllers, without a formatting library (controllers
// see the plugin API, Eigen and the standard library only): cat("joint ", 2, " of ", 3.5).
// Numbers print in the shortest form that reads back to the same double.
#pragma once

#include <string>
#include <string_view>
#include <type_traits>

#include "tvsim/params.h"

namespace tvsim::text {

inline void append(std::string& s, std::string_view v) { s += v; }
inline void append(std::string& s, const char* v) { s += v; }
inline void append(std::string& s, const std::string& v) { s += v; }
inline void append(std::string& s, char c) { s += c; }
template <class T>
  requires std::is_arithmetic_v<T>
void append(std::string& s, T v) {
  if constexpr (std::is_integral_v<T>) s += std::to_string(v);
  else s += number_to_string(double(v));
}

template <class... A>
std::string cat(const A&... a) {
  std::string s;
  (append(s, a), ...);
  return s;
}

}  // namespace tvsim::text
