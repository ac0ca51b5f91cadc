#include "planner/cli/campaign_report.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <map>

namespace swath::cli {
namespace {

using nlohmann::json;

std::vector<double> numbers(const std::vector<const json*>& runs, const char* key) {
  std::vector<double> v;
  for (const json* r : runs)
    if (r->contains(key) && (*r)[key].is_number()) v.push_back((*r)[key].get<double>());
  return v;
}

json mean_or_null(const std::vector<double>& v) {
  if (v.empty()) return nullptr;
  double s = 0.0;
  for (double x : v) s += x;
  return s / static_cast<double>(v.size());
}

json summary(const std::vector<const json*>& runs) {
  int successes = 0;
  std::map<std::string, int> failures;
  for (const json* r : runs) {
    if (r->value("mission_success", false))
      ++successes;
    else
      ++failures[(*r)["end_reason"].is_string() ? (*r)["end_reason"].get<std::string>() : "unknown"];
  }
  std::vector<const json*> succeeded;
  for (const json* r : runs)
    if (r->value("mission_success", false)) succeeded.push_back(r);
  const int n = static_cast<int>(runs.size());
  const auto [lo, hi] = wilson_interval_95(successes, n);
  const std::vector<double> eta = numbers(runs, "eta_c");
  const std::vector<double> containment = numbers(runs, "pose_bound_containment");
  auto total = [&](const char* key) {
    double s = 0.0;
    for (double x : numbers(runs, key)) s += x;
    return static_cast<long long>(std::lround(s));
  };
  const double p5 = quantile(eta, 0.05);
  return json{{"runs", n},
              {"successes", successes},
              {"success_rate", n > 0 ? static_cast<double>(successes) / n : 0.0},
              {"success_rate_ci95", {lo, hi}},
              {"eta_c_mean", mean_or_null(eta)},
              {"eta_c_p5", std::isnan(p5) ? json(nullptr) : json(p5)},
              {"safety_stop_s_mean", mean_or_null(numbers(runs, "safety_stop_s"))},
              {"geofence_breaches_total", total("geofence_breaches")},
              {"pedestrian_contacts_moving_total", total("pedestrian_contacts_moving")},
              {"pose_bound_containment_min",
               containment.empty() ? json(nullptr) : json(*std::min_element(containment.begin(), containment.end()))},
              {"pose_bound_containment_mean", mean_or_null(containment)},
              // Route length over duration means a speed only for a mission that drove it all.
              {"average_speed_mps_mean", mean_or_null(numbers(succeeded, "average_speed_mps"))},
              {"failures_by_end_reason", failures}};
}

std::string esc(const std::string& s) {
  std::string o;
  for (char c : s) {
    if (c == '<') o += "&lt;";
    else if (c == '>') o += "&gt;";
    else if (c == '&') o += "&amp;";
    else if (c == '"') o += "&quot;";
    else o += c;
  }
  return o;
}

std::string num(double v, const char* f = "%.3f") {
  char b[64];
  std::snprintf(b, sizeof b, f, v);
  return b;
}

std::string cell(const json& v, const char* f = "%.3f") {
  if (v.is_number_integer()) return v.dump();
  if (v.is_number()) return num(v.get<double>(), f);
  if (v.is_null()) return "&ndash;";
  return esc(v.is_string() ? v.get<std::string>() : v.dump());
}

constexpr double kW = 480, kH = 240, kPad = 40;

std::string svg_open(const std::string& title) {
  return "<figure><figcaption>" + esc(title) + "</figcaption><svg width=\"" + num(kW, "%.0f") + "\" height=\"" +
         num(kH, "%.0f") + "\" xmlns=\"http://www.w3.org/2000/svg\" font-size=\"11\">" +
         "<line x1=\"40\" y1=\"200\" x2=\"470\" y2=\"200\" stroke=\"#000\"/>"
         "<line x1=\"40\" y1=\"10\" x2=\"40\" y2=\"200\" stroke=\"#000\"/>";
}

// Bars with labels under them; heights scaled to the largest count.
std::string bar_chart(const std::string& title, const std::vector<std::pair<std::string, double>>& bars) {
  std::string s = svg_open(title);
  double top = 1.0;
  for (const auto& b : bars) top = std::max(top, b.second);
  const double slot = (kW - kPad - 10) / std::max<std::size_t>(bars.size(), 1);
  for (std::size_t i = 0; i < bars.size(); ++i) {
    const double h = 180.0 * bars[i].second / top;
    const double x = kPad + slot * static_cast<double>(i);
    s += "<rect x=\"" + num(x + 2, "%.1f") + "\" y=\"" + num(200 - h, "%.1f") + "\" width=\"" +
         num(std::max(slot - 4, 1.0), "%.1f") + "\" height=\"" + num(h, "%.1f") + "\" fill=\"#4a7\"/>";
    s += "<text x=\"" + num(x + slot / 2, "%.1f") + "\" y=\"" + num(195 - h, "%.1f") +
         "\" text-anchor=\"middle\">" + num(bars[i].second, "%.0f") + "</text>";
    s += "<text x=\"" + num(x + slot / 2, "%.1f") + "\" y=\"215\" text-anchor=\"middle\">" + esc(bars[i].first) +
         "</text>";
  }
  if (bars.empty()) s += "<text x=\"240\" y=\"110\" text-anchor=\"middle\">none</text>";
  return s + "</svg></figure>\n";
}

std::string eta_histogram(const json& runs) {
  constexpr int kBins = 10;  // eta_c from 0.5 to 1.0 in 5 % bins; lower values go to the first
  std::vector<std::pair<std::string, double>> bars;
  for (int i = 0; i < kBins; ++i) bars.push_back({num(50 + 5 * i, "%.0f"), 0.0});
  for (const json& r : runs) {
    if (!r.contains("eta_c") || !r["eta_c"].is_number()) continue;
    const int bin = std::clamp(static_cast<int>(std::floor((r["eta_c"].get<double>() - 0.5) / 0.05)), 0, kBins - 1);
    bars[static_cast<std::size_t>(bin)].second += 1;
  }
  return bar_chart("eta_c histogram (bins of 5 %, labelled by their lower edge in %; below 50 % in the first)", bars);
}

std::string failure_bars(const json& overall) {
  std::vector<std::pair<std::string, double>> bars;
  for (const auto& [reason, count] : overall["failures_by_end_reason"].items())
    bars.push_back({reason, count.get<double>()});
  return bar_chart("failed missions by end_reason", bars);
}

// max_error_while_vouched_m against max_pose_bound_m, one dot per run, with the line error = bound.
std::string error_scatter(const json& runs) {
  double top = 0.05;
  for (const json& r : runs)
    for (const char* k : {"max_error_while_vouched_m", "max_pose_bound_m"})
      if (r.contains(k) && r[k].is_number()) top = std::max(top, r[k].get<double>());
  top *= 1.1;
  std::string s = svg_open("pose error while vouched against the largest pose bound, per run (m); "
                           "below the diagonal: inside the bound");
  auto px = [&](double v) { return kPad + (kW - kPad - 10) * v / top; };
  auto py = [&](double v) { return 200 - 190 * v / top; };
  s += "<line x1=\"" + num(px(0), "%.1f") + "\" y1=\"" + num(py(0), "%.1f") + "\" x2=\"" + num(px(top), "%.1f") +
       "\" y2=\"" + num(py(top), "%.1f") + "\" stroke=\"#999\" stroke-dasharray=\"4\"/>";
  s += "<text x=\"470\" y=\"225\" text-anchor=\"end\">max_pose_bound_m (0-" + num(top, "%.2f") +
       ")</text><text x=\"44\" y=\"20\">max_error_while_vouched_m</text>";
  for (const json& r : runs) {
    if (!r.contains("max_pose_bound_m") || !r["max_pose_bound_m"].is_number() ||
        !r["max_error_while_vouched_m"].is_number())
      continue;
    const bool ok = r.value("mission_success", false);
    s += "<circle cx=\"" + num(px(r["max_pose_bound_m"].get<double>()), "%.1f") + "\" cy=\"" +
         num(py(r["max_error_while_vouched_m"].get<double>()), "%.1f") + "\" r=\"3\" fill=\"" +
         (ok ? "#27a" : "#c33") + "\"><title>" + esc(r["site"].get<std::string>()) + " run " +
         std::to_string(r["run"].get<int>()) + "</title></circle>";
  }
  return s + "</svg></figure>\n";
}

std::string summary_table(const json& summaries) {
  const char* keys[] = {"runs", "successes", "success_rate", "eta_c_mean", "eta_c_p5", "safety_stop_s_mean",
                        "geofence_breaches_total", "pedestrian_contacts_moving_total",
                        "pose_bound_containment_min", "pose_bound_containment_mean", "average_speed_mps_mean"};
  std::string s = "<table><tr><th>site</th>";
  for (const char* k : keys) s += std::string("<th>") + k + "</th>";
  s += "<th>success 95 % CI</th><th>failures by end_reason</th></tr>\n";
  auto row = [&](const std::string& name, const json& m) {
    s += "<tr><td>" + esc(name) + "</td>";
    for (const char* k : keys) s += "<td>" + cell(m[k]) + "</td>";
    s += "<td>" + num(m["success_rate_ci95"][0].get<double>()) + "&ndash;" +
         num(m["success_rate_ci95"][1].get<double>()) + "</td><td>" + esc(m["failures_by_end_reason"].dump()) +
         "</td></tr>\n";
  };
  for (const auto& [site, m] : summaries["per_site"].items()) row(site, m);
  row("all", summaries["overall"]);
  return s + "</table>\n";
}

std::string runs_table(const json& runs) {
  std::string s = "<table><tr><th>site</th><th>run</th><th>seed</th><th>draw</th><th>success</th><th>end_reason</th>"
                  "<th>eta_c</th><th>duration_s</th><th>safety_stop_s</th></tr>\n";
  for (const json& r : runs)
    s += "<tr><td>" + esc(r["site"].get<std::string>()) + "</td><td>" + cell(r["run"], "%.0f") + "</td><td>" +
         esc(r["seed"].dump()) + "</td><td>" + esc(r["draw"].get<std::string>()) + "</td><td>" +
         (r.value("mission_success", false) ? "yes" : "<b>no</b>") + "</td><td>" + cell(r["end_reason"]) +
         "</td><td>" + cell(r.value("eta_c", json(nullptr))) + "</td><td>" +
         cell(r.value("duration_s", json(nullptr)), "%.0f") + "</td><td>" +
         cell(r.value("safety_stop_s", json(nullptr)), "%.1f") + "</td></tr>\n";
  return s + "</table>\n";
}

}  // namespace

std::pair<double, double> wilson_interval_95(int successes, int n) {
  if (n <= 0) return {0.0, 1.0};
  constexpr double z = 1.96;
  const double p = static_cast<double>(successes) / n;
  const double denom = 1.0 + z * z / n;
  const double centre = (p + z * z / (2.0 * n)) / denom;
  const double half = z * std::sqrt(p * (1.0 - p) / n + z * z / (4.0 * n * n)) / denom;
  return {std::max(0.0, centre - half), std::min(1.0, centre + half)};
}

double quantile(std::vector<double> values, double p) {
  if (values.empty()) return std::numeric_limits<double>::quiet_NaN();
  std::sort(values.begin(), values.end());
  const double pos = std::clamp(p, 0.0, 1.0) * static_cast<double>(values.size() - 1);
  const auto i = static_cast<std::size_t>(std::floor(pos));
  const std::size_t j = std::min(i + 1, values.size() - 1);
  return values[i] + (values[j] - values[i]) * (pos - static_cast<double>(i));
}

json campaign_summaries(const json& runs) {
  std::map<std::string, std::vector<const json*>> by_site;
  std::vector<const json*> all;
  for (const json& r : runs) {
    by_site[r.at("site").get<std::string>()].push_back(&r);
    all.push_back(&r);
  }
  json per_site = json::object();
  for (const auto& [site, rs] : by_site) per_site[site] = summary(rs);
  return json{{"per_site", per_site}, {"overall", summary(all)}};
}

std::string campaign_html(const json& campaign) {
  const json& runs = campaign["runs"];
  std::string s =
      "<!DOCTYPE html>\n<html><head><meta charset=\"utf-8\"><title>swath campaign</title><style>"
      "body{font-family:sans-serif;margin:1em}table{border-collapse:collapse;font-size:12px}"
      "td,th{border:1px solid #ccc;padding:2px 6px}figure{display:inline-block;margin:0.5em}</style></head><body>\n";
  s += "<h1>swath campaign</h1><p>profile " + esc(campaign["profile"].get<std::string>()) + ", seed " +
       esc(campaign["seed"].dump()) + ", " + esc(campaign["runs_per_site"].dump()) + " runs per site</p>\n";
  s += "<h2>Summary</h2>" + summary_table(campaign["summary"]);
  s += eta_histogram(runs) + failure_bars(campaign["summary"]["overall"]) + error_scatter(runs);
  s += "<h2>Runs</h2>" + runs_table(runs) + "</body></html>\n";
  return s;
}

}  // namespace swath::cli
