// Long work the page starts and watches: a child process (the `swath` binary itself, e.g.
// `swath plan SITE -o OUT`) whose stderr lines are kept for the page to poll.
#pragma once

#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include <nlohmann/json.hpp>

namespace swath::serve {

class Jobs {
 public:
  ~Jobs();
  // Starts argv (argv[0] an absolute path) with stdout and stderr captured; `on_done(exit_code)`
  // runs in the job's thread when it ends and returns extra JSON for the job's result.
  std::uint64_t start(const std::string& site, std::vector<std::string> argv,
                      std::function<nlohmann::json(int)> on_done);
  // {id, site, state: running|done|failed, exit_code, lines, result}; null for an unknown id.
  nlohmann::json status(std::uint64_t id) const;
  // Whether a job for `site` is running.
  bool busy(const std::string& site) const;

 private:
  struct Job {
    std::string site;
    std::string state = "running";
    int exit_code = -1;
    std::vector<std::string> lines;
    nlohmann::json result;
  };
  void run(std::uint64_t id, std::vector<std::string> argv, std::function<nlohmann::json(int)> on_done);
  mutable std::mutex mutex_;
  std::map<std::uint64_t, Job> jobs_;
  std::vector<std::thread> threads_;
  std::uint64_t next_id_ = 1;
};

}  // namespace swath::serve
