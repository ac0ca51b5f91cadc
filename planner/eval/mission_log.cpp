#include "planner/eval/mission_log.hpp"

#include <nlohmann/json.hpp>
#include <stdexcept>

#include "formats/mcap/mcap.hpp"

namespace swath::eval {

MissionLog read_mission_log(const std::filesystem::path& mcap_path) {
  auto file = mcap::read_file(mcap_path, {"/truth/pose", "/sim/estimate", "/sensors/gnss",
                                           "/sensors/heading", "/sensors/odom"});
  if (!file) throw std::runtime_error(file.error());
  MissionLog log;
  std::size_t index = 0;
  for (const mcap::Message& m : file->messages) {
    ++index;
    nlohmann::json j;
    try {
      j = nlohmann::json::parse(m.data);
      const double t = m.t_s();
      if (m.topic == "/truth/pose" || m.topic == "/sim/estimate") {
        TrajPoint p{t, {j.at("x").get<double>(), j.at("y").get<double>(), j.at("yaw").get<double>()},
                    j.value("tool", false)};
        (m.topic == "/truth/pose" ? log.truth : log.estimate).push_back(p);
      } else if (m.topic == "/sensors/gnss") {
        log.gnss.push_back({t, {j.at("x").get<double>(), j.at("y").get<double>()},
                            j.at("q").get<int>(), j.value("sigma", 0.0)});
      } else if (m.topic == "/sensors/heading") {
        log.heading.push_back({t, j.at("yaw").get<double>(), j.value("sigma", 0.0)});
      } else if (m.topic == "/sensors/odom") {
        log.odom.push_back({t, j.at("left_m").get<double>(), j.at("right_m").get<double>(),
                            j.value("tool", false)});
      }
    } catch (const nlohmann::json::exception& e) {
      throw std::runtime_error(mcap_path.string() + ": topic " + m.topic + ", message " +
                               std::to_string(index) + ": " + e.what());
    }
  }
  return log;
}

}  // namespace swath::eval
