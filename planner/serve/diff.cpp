// Line diff for the page's "review before saving": longest common subsequence of lines, shown
// as unified hunks with 3 lines of context.
#include <algorithm>
#include <cstdint>
#include <sstream>
#include <string>
#include <vector>

#include "planner/serve/site_edit.hpp"

namespace swath::serve {
namespace {

std::vector<std::string> lines_of(const std::string& text) {
  std::vector<std::string> out;
  std::istringstream s(text);
  std::string line;
  while (std::getline(s, line)) out.push_back(line);
  return out;
}

// One op per line of the merged sequence: ' ' kept, '-' removed, '+' added.
std::vector<std::pair<char, std::string>> edit_script(const std::vector<std::string>& a, const std::vector<std::string>& b) {
  const std::size_t n = a.size(), m = b.size();
  std::vector<std::pair<char, std::string>> ops;
  if (n * m > 16'000'000) {  // too big to align: show it replaced
    for (const auto& l : a) ops.emplace_back('-', l);
    for (const auto& l : b) ops.emplace_back('+', l);
    return ops;
  }
  std::vector<std::uint32_t> lcs((n + 1) * (m + 1), 0);
  auto at = [&](std::size_t i, std::size_t j) -> std::uint32_t& { return lcs[i * (m + 1) + j]; };
  for (std::size_t i = n; i-- > 0;) {
    for (std::size_t j = m; j-- > 0;) at(i, j) = a[i] == b[j] ? at(i + 1, j + 1) + 1 : std::max(at(i + 1, j), at(i, j + 1));
  }
  std::size_t i = 0, j = 0;
  while (i < n || j < m) {
    if (i < n && j < m && a[i] == b[j]) {
      ops.emplace_back(' ', a[i++]);
      ++j;
    } else if (i < n && (j == m || at(i + 1, j) >= at(i, j + 1))) {
      ops.emplace_back('-', a[i++]);  // removals before additions, as diff -u shows them
    } else {
      ops.emplace_back('+', b[j++]);
    }
  }
  return ops;
}

}  // namespace

std::string unified_diff(const std::string& name, const std::string& before, const std::string& after) {
  const auto ops = edit_script(lines_of(before), lines_of(after));
  std::string out = (before.empty() ? "--- /dev/null\n" : "--- a/" + name + "\n") + "+++ b/" + name + "\n";
  const std::size_t ctx = 3;
  std::size_t k = 0;
  while (k < ops.size()) {
    if (ops[k].first == ' ') {
      ++k;
      continue;
    }
    std::size_t start = k >= ctx ? k - ctx : 0, end = k;
    // Extend the hunk while the next change lies within 2 * ctx kept lines.
    while (end < ops.size()) {
      std::size_t next = end;
      while (next < ops.size() && ops[next].first == ' ') ++next;
      if (next == ops.size() || next - end > 2 * ctx) break;
      end = next + 1;
      while (end < ops.size() && ops[end].first != ' ') ++end;
    }
    end = std::min(ops.size(), end + ctx);
    std::size_t a0 = 0, b0 = 0, a_len = 0, b_len = 0;
    for (std::size_t q = 0; q < start; ++q) {
      a0 += ops[q].first != '+';
      b0 += ops[q].first != '-';
    }
    for (std::size_t q = start; q < end; ++q) {
      a_len += ops[q].first != '+';
      b_len += ops[q].first != '-';
    }
    out += "@@ -" + std::to_string(a0 + (a_len ? 1 : 0)) + "," + std::to_string(a_len) + " +" +
           std::to_string(b0 + (b_len ? 1 : 0)) + "," + std::to_string(b_len) + " @@\n";
    for (std::size_t q = start; q < end; ++q) out += ops[q].first + ops[q].second + "\n";
    k = end;
  }
  return out;
}

}  // namespace swath::serve
