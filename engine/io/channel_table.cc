#include "engine/io/channel_table.h"

#include <stdexcept>

namespace tvsim {

void ChannelTable::add(const std::string& name, const std::string& unit, std::function<double()> get) {
  if (name.empty() || name.find_first_of(",\"\n[]") != std::string::npos)
    throw std::invalid_argument("log channel name '" + name + "' is empty or has , \" [ ] or a newline");
  if (!index_.emplace(name, channels_.size()).second)
    throw std::invalid_argument("log channel '" + name + "' is declared twice");
  channels_.push_back({name, unit, std::move(get)});
}

const Channel* ChannelTable::find(const std::string& name) const {
  const auto it = index_.find(name);
  return it == index_.end() ? nullptr : &channels_[it->second];
}

bool glob_match(const std::string& p, const std::string& s) {
  // Iterative matcher with single-star backtracking: linear in practice, no recursion.
  size_t pi = 0, si = 0, star = std::string::npos, mark = 0;
  while (si < s.size()) {
    if (pi < p.size() && (p[pi] == '?' || p[pi] == s[si])) { ++pi; ++si; }
    else if (pi < p.size() && p[pi] == '*') { star = pi++; mark = si; }
    else if (star != std::string::npos) { pi = star + 1; si = ++mark; }
    else return false;
  }
  while (pi < p.size() && p[pi] == '*') ++pi;
  return pi == p.size();
}

std::vector<const Channel*> ChannelTable::select(const std::vector<std::string>& patterns) const {
  std::vector<const Channel*> out;
  for (const auto& c : channels_) {
    for (const auto& p : patterns) {
      if (glob_match(p, c.name)) { out.push_back(&c); break; }
    }
  }
  return out;
}

std::string channel_header(const std::string& name, const std::string& unit) {
  return unit.empty() ? name : name + "[" + unit + "]";
}

}  // namespace tvsim
