// The log channels of one run: physics, controllers and observers declare them by name,
// unit and meaning, one at a time or in groups sampled by one call; the log picks the ones
// the scene selects and reads them through a ChannelSampler, each group once per sample.
#pragma once

#include "tvsim/export.h"
#include <functional>
#include <memory>
#include <string>
#include <unordered_map>
#include <vector>

#include "tvsim/controller.h"

namespace tvsim {

// Channels declared together (Channels::add_group): one call writes all their values.
struct ChannelGroup {
  std::function<void(double*)> sample;
  int size = 0;
};

struct Channel {
  std::string name;         // e.g. "arm.q1"
  std::string unit;         // e.g. "rad"; "1" or "" for a pure number
  std::string description;  // one line; "" when the source gave none
  std::function<double()> read;               // a channel of its own (Channels::add) ...
  std::shared_ptr<const ChannelGroup> group;  // ... or member `index` of a group
  int index = 0;
  // The value now (a group's member samples its whole group: for single reads; a log reads
  // through a ChannelSampler).
  double get() const;
};

// Public to the front ends (the Python package): exported from libtvsim.so (tvsim/export.h).
class TVSIM_API ChannelTable : public Channels {
 public:
  using Channels::add;
  void add(const std::string& name, const std::string& unit, const std::string& description,
           std::function<double()> get) override;
  void add_group(const std::vector<ChannelInfo>& channels, std::function<void(double* out)> sample) override;
  const std::vector<Channel>& all() const { return channels_; }
  const Channel* find(const std::string& name) const;
  // Channels whose names match any of the glob patterns ('*', '?'), in declaration order.
  std::vector<const Channel*> select(const std::vector<std::string>& patterns) const;

 private:
  void check_name(const std::string& name) const;
  std::vector<Channel> channels_;
  std::unordered_map<std::string, size_t> index_;  // name -> position in channels_
};

// Reads a selection of channels at once, in the selection's order: every group with a
// member in the selection is sampled once (straight into the output when the selection
// holds the whole group in its order), every other channel by its getter.
class ChannelSampler {
 public:
  ChannelSampler() = default;
  explicit ChannelSampler(const std::vector<const Channel*>& channels);
  size_t size() const { return size_; }
  void sample(double* out) const;  // size() values

 private:
  struct Part {
    const std::function<double()>* read = nullptr;  // a single channel
    const ChannelGroup* group = nullptr;            // or a group
    size_t at = 0;                                  // where its first value goes
    bool direct = false;                            // the whole group, in order, from `at`
    std::vector<std::pair<int, size_t>> scatter;    // (member, position) otherwise
  };
  std::vector<Part> parts_;
  size_t size_ = 0;
  mutable std::vector<double> scratch_;
};

bool glob_match(const std::string& pattern, const std::string& text);

// "name[unit]" as it appears in a CSV header; "name" when the unit is empty.
std::string channel_header(const std::string& name, const std::string& unit);

}  // namespace tvsim
