#include "executor/mission/bt/trees.hpp"

#include <cstdio>

namespace swath::exec::bt {

std::string mission_tree_text() {
  return "fallback Mission\n"
         "  reactive_sequence WhileBatterySuffices\n"
         "    BatterySufficient\n"
         "    sequence Coverage\n"
         "      ExtractRouteGoals\n"
         "      Undock\n"
         "      NavigateRoute\n"
         "      Dock\n"
         "  ReturnToDock\n";
}

std::string navigation_tree_text(const NavigationTreeParams& p) {
  char buf[640];
  std::snprintf(buf, sizeof buf,
                "sequence Navigation\n"
                "  GetToRouteStart\n"
                "  recovery FollowRoute retries=%d\n"
                "    PlanAndFollow\n"
                "    round_robin Recoveries\n"
                "      ClearCostmaps\n"
                "      Spin angle_rad=%.17g\n"
                "      Wait duration_s=%.17g\n"
                "      BackUp distance_m=%.17g speed_mps=%.17g\n",
                p.retries, p.spin_rad, p.wait_s, p.backup_m, p.backup_speed_mps);
  return buf;
}

namespace {

// Builds a leaf with the factory, recording the first failure.
struct LeafMaker {
  Tree& tree;
  const LeafFactory& factory;
  std::string error;
  Node* operator()(std::string_view name, Attributes attrs = {}) {
    std::string why;
    auto leaf = factory(name, attrs, why);
    if (!leaf) {
      if (error.empty()) error = "leaf '" + std::string(name) + "': " + (why.empty() ? "unknown" : why);
      return nullptr;
    }
    return &tree.adopt(std::move(leaf));
  }
};

std::string num(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.17g", v);
  return b;
}

}  // namespace

Result<Tree> build_mission_tree(const LeafFactory& make_leaf) {
  Tree tree;
  LeafMaker leaf{tree, make_leaf, {}};
  auto& root = tree.make<Fallback>("Mission");
  auto& guarded = tree.make<ReactiveSequence>("WhileBatterySuffices");
  auto& coverage = tree.make<Sequence>("Coverage");
  Node* battery = leaf("BatterySufficient");
  Node* extract = leaf("ExtractRouteGoals");
  Node* undock = leaf("Undock");
  Node* navigate = leaf("NavigateRoute");
  Node* dock = leaf("Dock");
  Node* ret = leaf("ReturnToDock");
  if (!leaf.error.empty()) return make_error(leaf.error);
  coverage.add_child(*extract);
  coverage.add_child(*undock);
  coverage.add_child(*navigate);
  coverage.add_child(*dock);
  guarded.add_child(*battery);
  guarded.add_child(coverage);
  root.add_child(guarded);
  root.add_child(*ret);
  tree.set_root(root);
  return tree;
}

Result<Tree> build_navigation_tree(const NavigationTreeParams& p, const LeafFactory& make_leaf) {
  Tree tree;
  LeafMaker leaf{tree, make_leaf, {}};
  auto& root = tree.make<Sequence>("Navigation");
  auto& follow = tree.make<Recovery>("FollowRoute", p.retries);
  auto& recoveries = tree.make<RoundRobin>("Recoveries");
  Node* start = leaf("GetToRouteStart");
  Node* plan = leaf("PlanAndFollow");
  Node* clear = leaf("ClearCostmaps");
  Node* spin = leaf("Spin", {{{"angle_rad", num(p.spin_rad)}}});
  Node* wait = leaf("Wait", {{{"duration_s", num(p.wait_s)}}});
  Node* back = leaf("BackUp", {{{"distance_m", num(p.backup_m)}, {"speed_mps", num(p.backup_speed_mps)}}});
  if (!leaf.error.empty()) return make_error(leaf.error);
  recoveries.add_child(*clear);
  recoveries.add_child(*spin);
  recoveries.add_child(*wait);
  recoveries.add_child(*back);
  follow.add_child(*plan);
  follow.add_child(recoveries);
  root.add_child(*start);
  root.add_child(follow);
  tree.set_root(root);
  return tree;
}

}  // namespace swath::exec::bt
