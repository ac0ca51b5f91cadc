// `swath prepare SITE_DIR [-o OUT]`: the site survey in, prepare.json, site.geojson and
// prepare.png out. Everything is computed before anything is written, so a failing site
// leaves no output that looks valid.
#include <cstdio>
#include <filesystem>
#include <memory>
#include <stdexcept>
#include <string>

#include "formats/site/site.hpp"
#include "planner/cli/commands.hpp"
#include "planner/prepare/prepare.hpp"

namespace swath::cli {

void add_prepare(CLI::App& app) {
  struct Args {
    std::string site_dir;
    std::string out;
  };
  auto args = std::make_shared<Args>();
  CLI::App* cmd = app.add_subcommand("prepare", "site survey -> boundary, obstacles, clusters, admissible region");
  cmd->add_option("SITE_DIR", args->site_dir, "folder holding site.toml")->required();
  cmd->add_option("-o,--out", args->out, "output folder (default out/<site name>)");
  cmd->callback([args] {
    auto site = load_site(args->site_dir);
    if (!site) throw std::runtime_error(site.error());
    std::fprintf(stderr, "prepare %s: reading the survey in %s\n", site->name.c_str(), args->site_dir.c_str());
    const PreparedSite p = prepare_site(*site);
    const auto& r = p.report;
    std::fprintf(stderr, "prepare %s: boundary %zu vertices, %.1f m2 (%s)\n", site->name.c_str(), p.boundary.size(),
                 r.field_area_m2, r.perimeter.source.c_str());
    std::fprintf(stderr, "prepare %s: %zu obstacles, %.1f m2; %zu clusters (%zu merged)\n", site->name.c_str(),
                 p.obstacles.size(), r.obstacle_area_m2, p.clusters.size(), r.clusters_merged);
    std::fprintf(stderr, "prepare %s: admissible %.1f m2 in %zu component(s)\n", site->name.c_str(),
                 r.admissible_area_m2, r.components);
    for (const std::string& w : r.warnings) std::fprintf(stderr, "prepare %s: warning: %s\n", site->name.c_str(), w.c_str());
    const std::filesystem::path out = args->out.empty() ? std::filesystem::path("out") / site->name : std::filesystem::path(args->out);
    write_prepare_outputs(p, out);
    std::fprintf(stderr, "prepare %s: wrote %s\n", site->name.c_str(), out.string().c_str());
  });
}

}  // namespace swath::cli
