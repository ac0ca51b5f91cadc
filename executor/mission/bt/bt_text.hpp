// Trees from a small declarative text (documented in README.md):
//
//   # comment
//   fallback MissionRoot            <- control node: kind [name] [key=value ...]
//     reactive_sequence
//       BatterySufficient           <- leaf: name [key=value ...], made by the LeafFactory
//       ...
//     recovery retries=6
//
// One node per line; a child is indented two spaces deeper than its parent.
#pragma once

#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "executor/mission/bt/bt.hpp"
#include "formats/geo/result.hpp"

namespace swath::exec::bt {

struct Attributes {
  std::vector<std::pair<std::string, std::string>> values;
  const std::string* find(std::string_view key) const;
  // The value as a number; `fallback` when absent; nullopt when present but not a number.
  std::optional<double> number(std::string_view key, double fallback) const;
};

// Makes the leaf called `name`, or returns nullptr and says why in `error`.
using LeafFactory = std::function<std::unique_ptr<Node>(
    std::string_view name, const Attributes& attributes, std::string& error)>;

// Errors name the line number and what is wrong with it.
Result<Tree> parse_tree(std::string_view text, const LeafFactory& make_leaf);

}  // namespace swath::exec::bt
