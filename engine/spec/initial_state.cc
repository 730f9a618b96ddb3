#include "engine/spec/initial_state.h"

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <sstream>

#include "tvsim/error.h"

namespace tvsim {
namespace {

std::string what(const std::string& attr) {
  return attr.rfind("--", 0) == 0 ? "option '" + attr + "'" : "attribute '" + attr + "'";
}

// One strict number: the whole token a finite decimal (no hexadecimal, NaN or infinity).
bool strict_number(const std::string& tok, double& out) {
  if (tok.empty() || tok.find_first_of("xXnNiI") != std::string::npos) return false;
  char* end = nullptr;
  errno = 0;
  const double v = std::strtod(tok.c_str(), &end);
  if (end != tok.c_str() + tok.size() || !std::isfinite(v)) return false;
  out = v;
  return true;
}

std::vector<double> numbers_of(const std::string& text, char sep_extra, bool& ok) {
  std::vector<double> out;
  std::string tok;
  ok = true;
  auto flush = [&] {
    if (tok.empty()) return;
    double v = 0;
    if (!strict_number(tok, v)) ok = false;
    out.push_back(v);
    tok.clear();
  };
  for (char c : text) {
    if (std::isspace(static_cast<unsigned char>(c)) || c == sep_extra) flush();
    else tok += c;
  }
  flush();
  return out;
}

}  // namespace

std::vector<double> parse_numbers(const std::string& text, int count, const SourceLoc& loc, const std::string& element,
                                  const std::string& attr) {
  bool ok = true;
  std::vector<double> v = numbers_of(text, ',', ok);
  if (!ok || (count >= 0 && int(v.size()) != count))
    throw InputError(loc, element,
                     what(attr) + ": expected " + (count >= 0 ? std::to_string(count) + " finite numbers" :
                                                                std::string("finite numbers")) +
                         ", got '" + text + "'");
  return v;
}

std::vector<JointValue> parse_joint_values(const std::string& text, const SourceLoc& loc, const std::string& element,
                                           const std::string& attr) {
  std::vector<JointValue> out;
  std::istringstream in(text);
  std::string item;
  while (in >> item) {
    const size_t colon = item.rfind(':');
    if (colon == std::string::npos || colon == 0 || colon + 1 == item.size())
      throw InputError(loc, element, what(attr) + ": expected JOINT:VALUE items, got '" + item + "'");
    JointValue jv;
    jv.joint = item.substr(0, colon);
    bool ok = true;
    jv.value = numbers_of(item.substr(colon + 1), ',', ok);
    if (!ok || jv.value.empty())
      throw InputError(loc, element,
                       what(attr) + ": joint '" + jv.joint + "': '" + item.substr(colon + 1) +
                           "' is not a finite number (or comma-separated numbers)");
    for (const auto& o : out)
      if (o.joint == jv.joint) throw InputError(loc, element, what(attr) + ": joint '" + jv.joint + "' is given twice");
    out.push_back(std::move(jv));
  }
  return out;
}

void set_joint_values(std::vector<MultibodySpec*> bodies, const std::vector<JointValue>& values, bool rates,
                      const SourceLoc& loc, const std::string& element, const std::string& attr) {
  for (const JointValue& jv : values) {
    JointSpec* j = nullptr;
    for (MultibodySpec* mb : bodies) {
      for (auto& l : mb->links) if (l.joint.name == jv.joint) { j = &l.joint; break; }
      if (j) break;
    }
    if (!j) {
      std::string names;
      for (MultibodySpec* mb : bodies)
        for (const auto& l : mb->links)
          if (l.joint.type != JointType::Fixed) names += (names.empty() ? "" : ", ") + l.joint.name;
      throw InputError(loc, element,
                       what(attr) + ": no joint named '" + jv.joint + "' (" +
                           (names.empty() ? std::string("the model has no moving joint") : "joints: " + names) + ")");
    }
    const std::string at = what(attr) + ": joint '" + jv.joint + "'";
    const size_t n = jv.value.size();
    switch (j->type) {
      case JointType::Fixed: throw InputError(loc, element, at + " is fixed: it has no position or rate");
      case JointType::Revolute:
      case JointType::Prismatic: {
        if (n != 1) throw InputError(loc, element, at + ": expected one number, got " + std::to_string(n));
        const double v = jv.value[0];
        if (rates) {
          j->qd0 = v;
          break;
        }
        if (j->limited && (v < j->lower || v > j->upper)) {
          std::ostringstream m;
          m.precision(12);
          m << at << ": " << v << " is outside its stops [" << j->lower << ", " << j->upper << "] "
            << (j->type == JointType::Revolute ? "rad" : "m");
          throw InputError(loc, element, m.str());
        }
        j->q0 = v;
        break;
      }
      case JointType::Spherical: {
        if (rates) {
          if (n != 3) throw InputError(loc, element, at + " (spherical): expected an angular velocity x,y,z [rad/s]");
          j->w0_spherical = Vec3(jv.value[0], jv.value[1], jv.value[2]);
          break;
        }
        if (n != 4) throw InputError(loc, element, at + " (spherical): expected a quaternion w,x,y,z");
        const Quat q(jv.value[0], jv.value[1], jv.value[2], jv.value[3]);
        if (!(std::fabs(q.norm() - 1.0) <= 1e-3))
          throw InputError(loc, element, at + " (spherical): the quaternion's norm must be within 1e-3 of 1");
        j->q0_spherical = q.normalized();
        break;
      }
    }
  }
}

}  // namespace tvsim
