#include "engine/io/channel_table.h"

#include <algorithm>
#include <map>
#include <stdexcept>

namespace tvsim {

double Channel::get() const {
  if (read) return read();
  std::vector<double> v(size_t(group->size));
  group->sample(v.data());
  return v[size_t(index)];
}

void ChannelTable::check_name(const std::string& name) const {
  if (name.empty() || name.find_first_of(",\"\n[]") != std::string::npos)
    throw std::invalid_argument("log channel name '" + name + "' is empty or has , \" [ ] or a newline");
  if (index_.count(name)) throw std::invalid_argument("log channel '" + name + "' is declared twice");
}

void ChannelTable::add(const std::string& name, const std::string& unit, const std::string& description,
                       std::function<double()> get) {
  check_name(name);
  if (!get) throw std::invalid_argument("log channel '" + name + "' has no getter");
  index_.emplace(name, channels_.size());
  channels_.push_back({name, unit, description, std::move(get), nullptr, 0});
}

void ChannelTable::add_group(const std::vector<ChannelInfo>& channels, std::function<void(double* out)> sample) {
  if (channels.empty()) return;
  if (!sample) throw std::invalid_argument("log channel '" + channels.front().name + "': its group has no sampler");
  for (size_t i = 0; i < channels.size(); ++i) {
    check_name(channels[i].name);
    for (size_t j = 0; j < i; ++j)
      if (channels[j].name == channels[i].name)
        throw std::invalid_argument("log channel '" + channels[i].name + "' is declared twice");
  }
  auto g = std::make_shared<ChannelGroup>();
  g->sample = std::move(sample);
  g->size = int(channels.size());
  for (size_t i = 0; i < channels.size(); ++i) {
    index_.emplace(channels[i].name, channels_.size());
    channels_.push_back({channels[i].name, channels[i].unit, channels[i].description, nullptr, g, int(i)});
  }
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

ChannelSampler::ChannelSampler(const std::vector<const Channel*>& channels) : size_(channels.size()) {
  std::map<const ChannelGroup*, size_t> part_of;  // group -> its part
  size_t widest = 0;
  for (size_t pos = 0; pos < channels.size(); ++pos) {
    const Channel* c = channels[pos];
    if (!c->group) {
      Part p;
      p.read = &c->read;
      p.at = pos;
      parts_.push_back(std::move(p));
      continue;
    }
    auto [it, fresh] = part_of.emplace(c->group.get(), parts_.size());
    if (fresh) {
      Part p;
      p.group = c->group.get();
      p.at = pos;
      parts_.push_back(std::move(p));
      widest = std::max(widest, size_t(c->group->size));
    }
    parts_[it->second].scatter.emplace_back(c->index, pos);
  }
  for (Part& p : parts_) {
    if (!p.group || p.scatter.size() != size_t(p.group->size)) continue;
    bool in_order = true;
    for (size_t i = 0; i < p.scatter.size(); ++i)
      in_order = in_order && p.scatter[i].first == int(i) && p.scatter[i].second == p.at + i;
    p.direct = in_order;
    if (in_order) p.scatter.clear();
  }
  scratch_.resize(widest);
}

void ChannelSampler::sample(double* out) const {
  for (const Part& p : parts_) {
    if (p.read) {
      out[p.at] = (*p.read)();
    } else if (p.direct) {
      p.group->sample(out + p.at);
    } else {
      p.group->sample(scratch_.data());
      for (const auto& [member, pos] : p.scatter) out[pos] = scratch_[size_t(member)];
    }
  }
}

std::string channel_header(const std::string& name, const std::string& unit) {
  return unit.empty() ? name : name + "[" + unit + "]";
}

}  // namespace tvsim
