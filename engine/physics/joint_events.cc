#include "engine/physics/joint_events.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include <fmt/format.h>

#include "tvsim/error.h"
#include "engine/physics/bullet_plant.h"

namespace tvsim {

namespace {
constexpr int kMaxEvents = 1000;  // per step
}  // namespace

JointEventStepper::JointEventStepper(std::vector<EventPlant> plants, int n) : n_(n) {
  for (const EventPlant& p : plants)
    if (p.plant->guard_count() > 0) {
      plants_.push_back(p);
      goff_.push_back(ng_);
      ng_ += p.plant->guard_count();
    }
  y0_.resize(size_t(n)); ylo_.resize(size_t(n)); ytry_.resize(size_t(n));
}

void JointEventStepper::eval(double t, const double* y, std::vector<double>& g) {
  g.resize(size_t(ng_));
  for (size_t p = 0; p < plants_.size(); ++p) plants_[p].plant->guards(t, y + plants_[p].offset, g.data() + goff_[p]);
}

double JointEventStepper::smallest(const std::vector<double>& g) const {
  double s = std::numeric_limits<double>::infinity();
  for (int k : watch_) s = std::min(s, g[size_t(k)]);
  return s;
}

std::string JointEventStepper::describe(const std::vector<long>& counts) const {
  std::vector<std::pair<long, int>> order;
  for (int k = 0; k < ng_; ++k)
    if (counts[size_t(k)] > 0) order.push_back({counts[size_t(k)], k});
  std::sort(order.rbegin(), order.rend());
  std::string out;
  for (size_t i = 0; i < order.size() && i < 8; ++i) {
    const int k = order[i].second;
    size_t p = 0;
    while (p + 1 < plants_.size() && goff_[p + 1] <= k) ++p;
    const int local = k - goff_[p];
    const BulletPlant& pl = *plants_[p].plant;
    const PlantEventJoint& j = pl.event_joints()[size_t(local / 3)];
    static const char* kinds[3] = {"reached a stop", "reversed its slip", "released"};
    out += fmt::format("{}body '{}' joint '{}' {} {} times", i ? ", " : "", pl.name(), pl.model().links[size_t(j.link)].joint,
                       kinds[local % 3], order[i].first);
  }
  if (order.size() > 8) out += fmt::format(" (and {} more)", order.size() - 8);
  return out;
}

bool JointEventStepper::step(double t, double h, double* y, const Integrate& integrate) {
  bool changed = false;
  for (const EventPlant& p : plants_) changed |= p.plant->settle_joint_modes(t, y + p.offset, h);
  std::copy(y, y + n_, y0_.begin());
  double ts = t;
  const double te = t + h;
  integrate(ts, te - ts, y);
  std::vector<long> counts;
  std::vector<int> fired;
  for (int event = 0;; ++event) {
    eval(te, y, g_);
    watch_.clear();
    for (int k = 0; k < ng_; ++k)
      if (g_[size_t(k)] < 0.0) watch_.push_back(k);
    if (watch_.empty()) break;
    if (counts.empty()) counts.assign(size_t(ng_), 0);
    if (event >= kMaxEvents)
      throw RunError(fmt::format("joint stops and friction: {} events in the step from t = {} s to {} s and no end of "
                                 "them: {}", event, t, te, describe(counts)));
    // Bracket [lo, hi] of the first crossing after ts: smallest(lo) >= 0 > smallest(hi).
    eval(ts, y0_.data(), gtry_);
    double lo = 0.0, hi = te - ts;
    double glo = std::max(smallest(gtry_), 0.0), ghi = smallest(g_);
    ghi_ = g_;
    std::copy(y0_.begin(), y0_.end(), ylo_.begin());
    int last = 0;
    for (int it = 0; it < 200 && hi - lo > 1e-12 * h; ++it) {
      double s = hi - ghi * (hi - lo) / (ghi - glo);
      if (!(s > lo && s < hi)) s = 0.5 * (lo + hi);
      std::copy(y0_.begin(), y0_.end(), ytry_.begin());
      integrate(ts, s, ytry_.data());
      eval(ts + s, ytry_.data(), gtry_);
      const double g = smallest(gtry_);
      if (g < 0.0) {
        hi = s; ghi = g;
        ghi_ = gtry_;
        if (last == -1) glo *= 0.5;  // Illinois: the same end twice
        last = -1;
      } else {
        lo = s; glo = g;
        std::swap(ylo_, ytry_);
        if (last == +1) ghi *= 0.5;
        last = +1;
        if (g == 0.0) break;
      }
    }
    ts += lo;
    std::copy(ylo_.begin(), ylo_.end(), y);
    // The guards crossed by hi are this event's (those nearer than the bracket: one event).
    for (size_t p = 0; p < plants_.size(); ++p) {
      fired.clear();
      const int count = plants_[p].plant->guard_count();
      for (int k : watch_)
        if (k >= goff_[p] && k < goff_[p] + count && ghi_[size_t(k)] < 0.0) {
          fired.push_back(k - goff_[p]);
          ++counts[size_t(k)];
        }
      if (!fired.empty()) plants_[p].plant->joint_event(ts, y + plants_[p].offset, h, fired);
    }
    ++events_;
    changed = true;
    std::copy(y, y + n_, y0_.begin());
    if (te - ts > 0.0) integrate(ts, te - ts, y);
  }
  return changed;
}

}  // namespace tvsim
