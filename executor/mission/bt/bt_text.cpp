#include "executor/mission/bt/bt_text.hpp"

#include <charconv>
#include <cmath>

namespace swath::exec::bt {

const std::string* Attributes::find(std::string_view key) const {
  for (const auto& [k, v] : values) {
    if (k == key) return &v;
  }
  return nullptr;
}

std::optional<double> Attributes::number(std::string_view key, double fallback) const {
  const std::string* v = find(key);
  if (v == nullptr) return fallback;
  double x = 0.0;
  const char* end = v->data() + v->size();
  auto [p, ec] = std::from_chars(v->data(), end, x);
  if (ec != std::errc() || p != end || !std::isfinite(x)) return std::nullopt;
  return x;
}

namespace {

std::vector<std::string_view> split_words(std::string_view s) {
  std::vector<std::string_view> words;
  std::size_t i = 0;
  while (i < s.size()) {
    while (i < s.size() && (s[i] == ' ' || s[i] == '\t')) ++i;
    std::size_t j = i;
    while (j < s.size() && s[j] != ' ' && s[j] != '\t') ++j;
    if (j > i) words.push_back(s.substr(i, j - i));
    i = j;
  }
  return words;
}

struct Open {
  int indent;
  Node* node;
  Control* control;  // nullptr for leaves: they take no children
};

std::string check_shape(const Node& n) {
  const bool control = n.kind() == "sequence" || n.kind() == "reactive_sequence" ||
                       n.kind() == "fallback" || n.kind() == "round_robin" || n.kind() == "recovery";
  if (control && n.child_count() == 0) return "'" + n.name() + "' (" + std::string(n.kind()) + ") has no children";
  if (n.kind() == "recovery" && n.child_count() != 2) return "'" + n.name() + "' (recovery) needs exactly two children";
  for (std::size_t i = 0; i < n.child_count(); ++i) {
    if (n.kind() == "subtree") break;
    if (std::string bad = check_shape(n.child(i)); !bad.empty()) return bad;
  }
  return {};
}

}  // namespace

Result<Tree> parse_tree(std::string_view text, const LeafFactory& make_leaf) {
  Tree tree;
  std::vector<Open> stack;
  int line_no = 0;
  std::size_t pos = 0;
  while (pos <= text.size()) {
    std::size_t eol = text.find('\n', pos);
    if (eol == std::string_view::npos) eol = text.size();
    std::string_view line = text.substr(pos, eol - pos);
    pos = eol + 1;
    ++line_no;
    if (const auto hash = line.find('#'); hash != std::string_view::npos) line = line.substr(0, hash);
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    const auto first = line.find_first_not_of(' ');
    if (first == std::string_view::npos) continue;
    const std::string where = "tree line " + std::to_string(line_no) + ": ";
    if (line.find('\t') != std::string_view::npos) return make_error(where + "tabs are not allowed, indent with spaces");
    const int indent = static_cast<int>(first);
    if (indent % 2 != 0) return make_error(where + "indent " + std::to_string(indent) + " is not a multiple of 2");

    const auto words = split_words(line);
    Attributes attrs;
    std::string label;
    for (std::size_t w = 1; w < words.size(); ++w) {
      const auto eq = words[w].find('=');
      if (eq == std::string_view::npos) {
        if (!label.empty()) return make_error(where + "unexpected word '" + std::string(words[w]) + "'");
        label = std::string(words[w]);
      } else {
        attrs.values.emplace_back(std::string(words[w].substr(0, eq)), std::string(words[w].substr(eq + 1)));
      }
    }

    while (!stack.empty() && stack.back().indent >= indent) stack.pop_back();
    Control* parent = nullptr;
    if (stack.empty()) {
      if (tree.root() != nullptr) return make_error(where + "a second root; a tree has one root");
      if (indent != 0) return make_error(where + "the root must not be indented");
    } else {
      if (stack.back().indent != indent - 2) return make_error(where + "indented more than one level below its parent");
      parent = stack.back().control;
      if (parent == nullptr) return make_error(where + "'" + stack.back().node->name() + "' is a leaf and takes no children");
    }

    const std::string_view kind = words[0];
    const std::string name = label.empty() ? std::string(kind) : label;
    Node* node = nullptr;
    Control* control = nullptr;
    if (kind == "sequence") {
      control = &tree.make<Sequence>(name);
    } else if (kind == "reactive_sequence") {
      control = &tree.make<ReactiveSequence>(name);
    } else if (kind == "fallback") {
      control = &tree.make<Fallback>(name);
    } else if (kind == "round_robin") {
      control = &tree.make<RoundRobin>(name);
    } else if (kind == "recovery") {
      const auto r = attrs.number("retries", -1.0);
      if (!r || *r < 0 || *r != std::floor(*r) || *r > 1000) {
        return make_error(where + "recovery needs retries=N (a whole number 0..1000)");
      }
      control = &tree.make<Recovery>(name, static_cast<int>(*r));
    } else {
      if (!label.empty()) return make_error(where + "a leaf takes key=value attributes only, not '" + label + "'");
      std::string error;
      auto leaf = make_leaf(kind, attrs, error);
      if (!leaf) return make_error(where + (error.empty() ? "unknown node '" + std::string(kind) + "'" : error));
      node = &tree.adopt(std::move(leaf));
    }
    if (control != nullptr) {
      if (kind != "recovery" && !attrs.values.empty()) {
        return make_error(where + std::string(kind) + " takes no attribute '" + attrs.values.front().first + "'");
      }
      node = control;
    }
    if (parent != nullptr) {
      if (parent->kind() == "recovery" && parent->child_count() == 2) {
        return make_error(where + "a recovery node takes exactly two children");
      }
      parent->add_child(*node);
    } else {
      tree.set_root(*node);
    }
    stack.push_back({indent, node, control});
  }
  if (tree.root() == nullptr) return make_error("tree: empty text");
  if (const std::string bad = check_shape(*tree.root()); !bad.empty()) return make_error("tree: " + bad);
  return tree;
}

}  // namespace swath::exec::bt
