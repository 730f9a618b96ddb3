#include <algorithm>
#include <cmath>

#include "engine/spec/spec.h"

namespace tvsim {

int TimeFunction::size() const {
  switch (kind) {
    case Kind::Constant: return int(offset.size());
    case Kind::Sine: return int(std::max(offset.size(), amplitude.size()));
    case Kind::Table: return values.empty() ? 0 : int(values.front().size());
  }
  return 0;
}

VecX TimeFunction::eval(double t) const {
  switch (kind) {
    case Kind::Constant: return offset;
    case Kind::Sine: {
      VecX off = offset.size() ? offset : VecX::Zero(amplitude.size());
      return off + amplitude * std::sin(2.0 * M_PI * frequency * t + phase);
    }
    case Kind::Table: {
      if (values.empty()) return VecX();
      if (t <= times.front()) return values.front();
      if (t >= times.back()) return values.back();
      auto it = std::upper_bound(times.begin(), times.end(), t);
      size_t i = size_t(it - times.begin());  // times[i-1] <= t < times[i]
      double w = (t - times[i - 1]) / (times[i] - times[i - 1]);
      return (1.0 - w) * values[i - 1] + w * values[i];
    }
  }
  return VecX();
}

}  // namespace tvsim
