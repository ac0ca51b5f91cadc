// What the page shows of a simulated (or recorded) mission: the replay of OUT/mission.mcap
// (true and estimated pose, tool state, safety stops) decimated for a time slider, and the
// planned ground the true trajectory left unswept, from the evaluation's own coverage sets.
#pragma once

#include <filesystem>

#include <nlohmann/json.hpp>

#include "formats/route/route.hpp"

namespace swath::serve {

// {duration_s, truth: [[t, x, y, yaw, tool]...], estimate: [...], stops: [{t0_s, t1_s, x, y,
// faults}]}, each pose list decimated to at most max_samples (every tool change kept). Throws
// naming the file on a damaged log.
nlohmann::json mission_replay(const std::filesystem::path& mcap_file, std::size_t max_samples = 3000);

// Planned-but-not-swept ground: S(plan) ∩ A minus S(exec) on the evaluation's raster, as
// rectangles (rows of cell_m merged while their span stays within a cell) in local metres:
// {cell_m, area_m2, polygons: [[[x, y] x4]...]}.
nlohmann::json unswept_ground(const Route& route, const std::filesystem::path& mcap_file, double cell_m = 0.05);

}  // namespace swath::serve
