// The paper's two trees (Fig. 3). Both exist as text (the default files, parsed at start-up) and
// as code; tests check the two agree. Leaves are made by the caller's LeafFactory:
//   mission:    BatterySufficient (condition), ExtractRouteGoals, Undock, NavigateRoute, Dock,
//               ReturnToDock
//   navigation: GetToRouteStart, PlanAndFollow, ClearCostmaps, Spin angle_rad, Wait duration_s,
//               BackUp distance_m speed_mps
#pragma once

#include <string>

#include "executor/mission/bt/bt_text.hpp"

namespace swath::exec::bt {

// Nav2's defaults (FACTS.md): 6 retries; spin 1.57 rad, wait 5 s, back up 0.30 m at 0.15 m/s.
struct NavigationTreeParams {
  int retries = 6;
  double spin_rad = 1.57;
  double wait_s = 5.0;
  double backup_m = 0.30;
  double backup_speed_mps = 0.15;
};

// Fallback[ ReactiveSequence[ BatterySufficient?, Sequence[ ExtractRouteGoals, Undock,
//   NavigateRoute, Dock ] ], ReturnToDock ]
std::string mission_tree_text();
// Sequence[ GetToRouteStart, Recovery(6)[ PlanAndFollow, RoundRobin[ ClearCostmaps, Spin,
//   Wait, BackUp ] ] ]
std::string navigation_tree_text(const NavigationTreeParams& p);

Result<Tree> build_mission_tree(const LeafFactory& make_leaf);
Result<Tree> build_navigation_tree(const NavigationTreeParams& p, const LeafFactory& make_leaf);

}  // namespace swath::exec::bt
