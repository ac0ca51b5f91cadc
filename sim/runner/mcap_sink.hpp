// The executor's log records (MissionLogSink) written into the mission's MCAP file, beside
// the simulator's own topics.
#pragma once

#include "executor/app/executor.hpp"
#include "formats/mcap/mcap.hpp"

namespace swath::sim {

class McapSink final : public exec::MissionLogSink {
 public:
  explicit McapSink(mcap::Writer& writer) : writer_(writer) {}
  void write(std::string_view topic, double t_s, std::string_view json) override {
    writer_.write_json(topic, t_s, json);
  }

 private:
  mcap::Writer& writer_;
};

}  // namespace swath::sim
