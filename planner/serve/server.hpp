// `swath serve`: the office review page and its JSON API over HTTP (cpp-httplib), for one
// sites folder. Routes (site names are folder names; anything else is refused with 400):
//   GET  /                              the page (web/ beside this file), /leaflet/... Debian's Leaflet
//   GET  /api/config                    {flash, signing}
//   GET  /api/sites                     every site with its status and plan.json / sim.json figures
//   GET  /api/sites/NAME                the site model (site_view.hpp); 422 with the CLI's message
//   GET  /api/sites/NAME/route          the planned route by segment kind (null: not planned)
//   GET  /api/sites/NAME/plan-image.png the plan image placed on the local frame
//   GET  /api/sites/NAME/replay         mission.mcap decimated; /unswept the unswept ground
//   GET  /api/sites/NAME/file/F         plan.png, plan.before.png, coverage.png, route.swr
//   POST /api/sites/NAME/edit           {hash, boundary, edges, obstacles, dock, save}: diff, then save
//   POST /api/sites/NAME/plan           {swath_angle_deg}: re-plan as a job; GET /api/jobs/ID
//   POST /api/sites/NAME/flash          {robot}: `swath flash` when this binary has it
// Errors are {"error": message} with a 4xx status (5xx only for a failure of the server itself).
// Requests another web site could make are refused (a Host or Origin that is not this server, a
// POST that is not application/json).
#pragma once

#include <filesystem>
#include <string>

namespace swath::serve {

struct ServeOptions {
  std::filesystem::path sites_dir = "sites";
  std::filesystem::path out_dir = "out";         // OUT/NAME holds each site's outputs
  std::string host = "127.0.0.1";
  int port = 8080;                                // 0: any free port
  std::filesystem::path web_dir;                  // the page's files
  std::filesystem::path leaflet_dir;              // Debian's libjs-leaflet
  std::filesystem::path swath_binary;             // for re-plan and flash jobs
  std::filesystem::path signing_key;              // optional: re-planned routes are signed
  bool flash_command = false;                     // the binary has `swath flash ROUTE --robot HOST`
  std::size_t max_body_bytes = 8u << 20;
};

// Serves until SIGINT/SIGTERM. Prints "swath serve: http://HOST:PORT/" on stdout once listening.
// Throws std::runtime_error when it cannot start (folder missing, port taken).
void serve(const ServeOptions& options);

}  // namespace swath::serve
