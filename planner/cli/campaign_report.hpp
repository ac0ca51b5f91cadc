// The figures and the page of `swath campaign` (campaign.cpp): per-site and overall summaries
// of the run records, and a self-contained HTML page (inline SVG, no scripts).
#pragma once

#include <nlohmann/json.hpp>
#include <string>
#include <utility>
#include <vector>

namespace swath::cli {

// Wilson score interval of a binomial proportion at 95 % (z = 1.96); {0, 1} for n = 0.
std::pair<double, double> wilson_interval_95(int successes, int n);

// The p-quantile (0..1) of the values, linearly interpolated; NaN for none.
double quantile(std::vector<double> values, double p);

// {"per_site": {site: summary}, "overall": summary} of the runs' records (campaign.json "runs").
nlohmann::json campaign_summaries(const nlohmann::json& runs);

// The whole campaign.json as a page.
std::string campaign_html(const nlohmann::json& campaign);

}  // namespace swath::cli
