#include "planner/serve/jobs.hpp"

#include <fcntl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <stdexcept>

namespace swath::serve {
namespace {

pid_t spawn(const std::vector<std::string>& argv, int out_fd) {
  std::vector<char*> args;
  for (const std::string& a : argv) args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);
  const pid_t pid = ::fork();
  if (pid < 0) throw std::runtime_error("fork failed");
  if (pid == 0) {
    const int null_fd = ::open("/dev/null", O_RDONLY);
    ::dup2(null_fd, 0);
    ::dup2(out_fd, 1);
    ::dup2(out_fd, 2);
    ::execv(args[0], args.data());
    std::perror(args[0]);
    ::_exit(127);
  }
  return pid;
}

int wait_for(pid_t pid) {
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0) {
    if (errno != EINTR) return 128;
  }
  return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
}

}  // namespace

Jobs::~Jobs() {
  for (std::thread& t : threads_) t.join();
}

std::uint64_t Jobs::start(const std::string& site, std::vector<std::string> argv,
                          std::function<nlohmann::json(int)> on_done) {
  std::lock_guard lock(mutex_);
  const std::uint64_t id = next_id_++;
  jobs_[id].site = site;
  threads_.emplace_back(&Jobs::run, this, id, std::move(argv), std::move(on_done));
  return id;
}

void Jobs::run(std::uint64_t id, std::vector<std::string> argv, std::function<nlohmann::json(int)> on_done) {
  int fds[2];
  int code = 127;
  if (::pipe2(fds, O_CLOEXEC) == 0) {
    const pid_t pid = spawn(argv, fds[1]);
    ::close(fds[1]);
    std::string pending;
    char buf[4096];
    for (ssize_t n; (n = ::read(fds[0], buf, sizeof buf)) != 0;) {
      if (n < 0) {
        if (errno == EINTR) continue;
        break;
      }
      pending.append(buf, static_cast<std::size_t>(n));
      for (std::size_t nl; (nl = pending.find('\n')) != std::string::npos; pending.erase(0, nl + 1)) {
        std::lock_guard lock(mutex_);
        jobs_[id].lines.push_back(pending.substr(0, nl));
      }
    }
    ::close(fds[0]);
    code = wait_for(pid);
    if (!pending.empty()) {
      std::lock_guard lock(mutex_);
      jobs_[id].lines.push_back(pending);
    }
  }
  nlohmann::json result;
  try {
    result = on_done(code);
  } catch (const std::exception& e) {
    result = {{"error", e.what()}};
  }
  std::lock_guard lock(mutex_);
  Job& job = jobs_[id];
  job.exit_code = code;
  job.result = std::move(result);
  job.state = code == 0 ? "done" : "failed";
}

nlohmann::json Jobs::status(std::uint64_t id) const {
  std::lock_guard lock(mutex_);
  auto it = jobs_.find(id);
  if (it == jobs_.end()) return nullptr;
  const Job& j = it->second;
  return {{"id", id}, {"site", j.site}, {"state", j.state}, {"exit_code", j.exit_code}, {"lines", j.lines},
          {"result", j.result}};
}

bool Jobs::busy(const std::string& site) const {
  std::lock_guard lock(mutex_);
  for (const auto& [id, j] : jobs_) {
    if (j.site == site && j.state == "running") return true;
  }
  return false;
}

}  // namespace swath::serve
