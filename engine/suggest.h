#pragma once
// "Did you mean ...?": the candidate nearest a mistyped word (a preset name, a preset
// key, a command-line option) by edit distance. Header-only; any thread.
#include <algorithm>
#include <string>
#include <vector>

namespace decm {

// Levenshtein distance: insertions, deletions and substitutions, each 1.
inline std::size_t edit_distance(const std::string& a, const std::string& b) {
  std::vector<std::size_t> row(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    std::size_t diag = row[0];
    row[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t up = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diag + (a[i - 1] == b[j - 1] ? 0 : 1)});
      diag = up;
    }
  }
  return row[b.size()];
}

// The nearest candidate when it is near enough to be a typo (at most a third of the
// word's letters, at least 2, changed), else "". Ties go to the first candidate.
inline std::string nearest_word(const std::string& word, const std::vector<std::string>& candidates) {
  const std::size_t most = std::max<std::size_t>(2, word.size() / 3);
  std::string best;
  std::size_t best_d = most + 1;
  for (const auto& c : candidates)
    if (const std::size_t d = edit_distance(word, c); d < best_d) {
      best_d = d;
      best = c;
    }
  return best;
}

// " (did you mean 'x'?)" or "".
inline std::string did_you_mean(const std::string& word, const std::vector<std::string>& candidates,
                                const std::string& prefix = "") {
  const std::string n = nearest_word(word, candidates);
  return n.empty() ? std::string() : " (did you mean '" + prefix + n + "'?)";
}

}  // namespace decm
