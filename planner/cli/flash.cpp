// `swath flash ROUTE --robot HOST[:PORT] [--at-dock]` sends a route to the robot's
// `swath-exec receive` and prints the plan hash now active there; `swath flash --status --robot
// HOST[:PORT]` prints what the robot holds. Protocol: formats/flash.
//
// The route is checked here first (a damaged or foreign file never leaves the office). A link
// that breaks (Wi-Fi) is retried with backoff, each attempt resuming from the byte the robot
// reports it holds; a refusal by the robot (signature, a running mission, a damaged route) and
// a port nobody listens on are final. Progress and retries go to stderr, the answer to stdout.
#include <chrono>
#include <cstdio>
#include <memory>
#include <stdexcept>
#include <string>
#include <thread>

#include "formats/flash/flash_link.hpp"
#include "formats/route/route_codec.hpp"
#include "planner/cli/commands.hpp"

namespace swath::cli {
namespace {

struct FlashArgs {
  std::string route;
  std::string robot;
  bool status = false;
  bool at_dock = false;
  int retries = 5;
  double connect_timeout_s = 5.0;
  double reply_timeout_s = 30.0;
};

// How one attempt ended.
struct Attempt {
  enum Kind { installed, refused, link_lost } kind = link_lost;
  bool final = false;  // link_lost: retrying cannot help
  std::string text;
  flash::InstallResult result;
};

struct Session {
  flash::Endpoint robot;
  std::string where;  // HOST:PORT
  int connect_ms = 5000;
  int reply_ms = 30000;
};

Attempt lost(const std::string& text, bool final = false) { return {Attempt::link_lost, final, text, {}}; }

// Bytes from `offset` to the end, a progress line on stderr at most once a second.
std::optional<Error> send_from(flash::Connection& c, const std::vector<std::uint8_t>& bytes, std::uint64_t offset,
                               const Session& s) {
  auto last = std::chrono::steady_clock::now();
  for (std::uint64_t at = offset; at < bytes.size(); at += flash::kMaxChunkBytes) {
    const std::size_t n = std::min<std::size_t>(flash::kMaxChunkBytes, bytes.size() - at);
    flash::Chunk chunk{at, {bytes.begin() + static_cast<std::ptrdiff_t>(at),
                            bytes.begin() + static_cast<std::ptrdiff_t>(at + n)}};
    if (auto err = c.send(chunk, s.reply_ms)) return err;
    if (std::chrono::steady_clock::now() - last > std::chrono::seconds(1)) {
      last = std::chrono::steady_clock::now();
      std::fprintf(stderr, "swath flash: sent %llu of %zu bytes\n", static_cast<unsigned long long>(at + n),
                   bytes.size());
    }
  }
  return std::nullopt;
}

Attempt answer(const Result<flash::Message>& reply) {
  if (!reply) return lost(reply.error());
  if (const auto* r = std::get_if<flash::Refused>(&*reply)) {
    return r->retry ? lost(r->text) : Attempt{Attempt::refused, true, r->text, {}};
  }
  if (const auto* r = std::get_if<flash::InstallResult>(&*reply)) return {Attempt::installed, true, r->text, *r};
  return lost(std::string("unexpected ") + flash::to_string(flash::message_type(*reply)) + " message", true);
}

Attempt try_flash(const Session& s, const std::vector<std::uint8_t>& bytes, const flash::Offer& offer) {
  flash::ConnectFailure failure;
  auto c = flash::Connection::connect(s.robot, s.connect_ms, &failure);
  if (!c) return lost(failure.message, failure.final);
  if (auto err = c->send(offer, s.reply_ms)) return lost(err->message);
  auto reply = c->receive(s.reply_ms);
  if (!reply || !std::holds_alternative<flash::Resume>(*reply)) return answer(reply);
  const std::uint64_t offset = std::get<flash::Resume>(*reply).offset;
  if (offset > bytes.size()) return lost("the robot reports byte " + std::to_string(offset) + " of a smaller route", true);
  if (offset > 0) {
    std::fprintf(stderr, "swath flash: the robot holds %llu of %zu bytes: resuming there\n",
                 static_cast<unsigned long long>(offset), bytes.size());
  }
  if (auto err = send_from(*c, bytes, offset, s)) return lost(err->message);
  if (auto err = c->send(flash::Commit{}, s.reply_ms)) return lost(err->message);
  return answer(c->receive(s.reply_ms));
}

// One line: the robot's answer, which names the plan hash now active (and, deferred, the one
// waiting for the next dock).
void print_result(const Session& s, const flash::InstallResult& r, PlanHash local) {
  if (r.route_plan_hash != local) {
    throw std::runtime_error(s.where + " answered for plan hash " + plan_hash_hex(r.route_plan_hash) + ", not " +
                             plan_hash_hex(local));
  }
  std::printf("%s: %s\n", s.where.c_str(), r.text.c_str());
}

void run_flash(const FlashArgs& a, const Session& s) {
  auto bytes = read_file_bytes(a.route);
  if (!bytes) throw std::runtime_error(bytes.error());
  auto decoded = decode_route(*bytes);
  if (!decoded) throw std::runtime_error(a.route + ": not flashed: " + decoded.error());
  const flash::Offer offer{flash::kProtocolVersion, a.at_dock, bytes->size(), flash::sha256(*bytes)};
  double backoff_s = 0.5;
  for (int attempt = 0;; ++attempt) {
    const Attempt r = try_flash(s, *bytes, offer);
    if (r.kind == Attempt::installed) return print_result(s, r.result, decoded->plan_hash);
    if (r.kind == Attempt::refused) throw std::runtime_error(s.where + " refused " + a.route + ": " + r.text);
    if (r.final || attempt >= a.retries) {
      throw std::runtime_error(s.where + ": " + r.text +
                               (attempt > 0 ? " (gave up after " + std::to_string(attempt + 1) + " attempts)" : ""));
    }
    std::fprintf(stderr, "swath flash: %s; retry %d of %d in %.1f s\n", r.text.c_str(), attempt + 1, a.retries,
                 backoff_s);
    std::this_thread::sleep_for(std::chrono::duration<double>(backoff_s));
    backoff_s = std::min(backoff_s * 2.0, 8.0);
  }
}

void run_status(const FlashArgs& a, const Session& s) {
  for (int attempt = 0;; ++attempt) {
    flash::ConnectFailure failure;
    auto c = flash::Connection::connect(s.robot, s.connect_ms, &failure);
    std::string error = failure.message;
    if (c) {
      auto reply = c->send(flash::StatusRequest{}, s.reply_ms) ? Result<flash::Message>(make_error("send failed"))
                                                                : c->receive(s.reply_ms);
      if (reply && std::holds_alternative<flash::Status>(*reply)) {
        std::printf("%s\n", std::get<flash::Status>(*reply).text.c_str());
        return;
      }
      if (reply && std::holds_alternative<flash::Refused>(*reply)) {
        throw std::runtime_error(s.where + ": " + std::get<flash::Refused>(*reply).text);
      }
      error = reply ? "unexpected answer" : reply.error();
    }
    if (failure.final || attempt >= a.retries) throw std::runtime_error(s.where + ": " + error);
    std::fprintf(stderr, "swath flash: %s; retry %d of %d\n", error.c_str(), attempt + 1, a.retries);
    std::this_thread::sleep_for(std::chrono::milliseconds(500));
  }
}

void run(const FlashArgs& a) {
  if (a.status == !a.route.empty()) {
    throw std::runtime_error(a.status ? "--status takes no ROUTE" : "expected ROUTE, or --status");
  }
  if (a.retries < 0 || a.retries > 100) throw std::runtime_error("--retries " + std::to_string(a.retries) + ": expected 0 to 100");
  for (double t : {a.connect_timeout_s, a.reply_timeout_s}) {
    if (!(t > 0.0 && t <= 600.0)) throw std::runtime_error("timeout " + std::to_string(t) + " s: expected 0 < s <= 600");
  }
  auto robot = flash::parse_endpoint(a.robot);
  if (!robot) throw std::runtime_error("--robot " + robot.error());
  const Session s{*robot, flash::to_string(*robot), static_cast<int>(a.connect_timeout_s * 1000),
                  static_cast<int>(a.reply_timeout_s * 1000)};
  a.status ? run_status(a, s) : run_flash(a, s);
}

}  // namespace

void add_flash(CLI::App& app) {
  auto args = std::make_shared<FlashArgs>();
  CLI::App* sub = app.add_subcommand("flash", "Send a route to a robot's `swath-exec receive`, or show what it holds");
  sub->add_option("ROUTE", args->route, "the .swr route file");
  sub->add_option("--robot", args->robot, "HOST[:PORT] of the robot's receiver (default port 7420)")->required();
  sub->add_flag("--status", args->status, "show the robot's slots, active route, signatures and pending route");
  sub->add_flag("--at-dock", args->at_dock, "if a mission is running, apply the route when the next one starts at the dock");
  sub->add_option("--retries", args->retries, "attempts after a broken link, with backoff 0.5 s doubling to 8 s (default 5)");
  sub->add_option("--connect-timeout", args->connect_timeout_s, "seconds to wait for a connection (default 5)");
  sub->add_option("--timeout", args->reply_timeout_s, "seconds to wait for the robot's answer (default 30)");
  sub->callback([args] { run(*args); });
}

}  // namespace swath::cli
