// The log channels of one run: physics, controllers and observers declare them by name
// and unit; the log picks the ones the scene selects.
#pragma once

#include <functional>
#include <string>
#include <unordered_map>
#include <vector>

#include "tvsim/controller.h"

namespace tvsim {

struct Channel {
  std::string name;   // e.g. "arm.q1"
  std::string unit;   // e.g. "rad"; "" for dimensionless
  std::function<double()> get;
};

class ChannelTable : public Channels {
 public:
  void add(const std::string& name, const std::string& unit, std::function<double()> get) override;
  const std::vector<Channel>& all() const { return channels_; }
  const Channel* find(const std::string& name) const;
  // Channels whose names match any of the glob patterns ('*', '?'), in declaration order.
  std::vector<const Channel*> select(const std::vector<std::string>& patterns) const;

 private:
  std::vector<Channel> channels_;
  std::unordered_map<std::string, size_t> index_;  // name -> position in channels_
};

bool glob_match(const std::string& pattern, const std::string& text);

// "name[unit]" as it appears in a CSV header; "name" when the unit is empty.
std::string channel_header(const std::string& name, const std::string& unit);

}  // namespace tvsim
