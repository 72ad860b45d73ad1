// Edit-distance suggestions and the unknown-name error every registry and table lookup raises.
#include "core/util/registry.h"

#include <algorithm>

namespace g2p {
namespace {

size_t EditDistance(const std::string& a, const std::string& b) {
  std::vector<size_t> row(b.size() + 1);
  for (size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (size_t i = 1; i <= a.size(); ++i) {
    size_t diag = row[0];
    row[0] = i;
    for (size_t j = 1; j <= b.size(); ++j) {
      const size_t up = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diag + (a[i - 1] == b[j - 1] ? 0 : 1)});
      diag = up;
    }
  }
  return row[b.size()];
}

}  // namespace

std::string DidYouMean(const std::string& word, const std::vector<std::string>& candidates) {
  std::string best;
  size_t best_d = std::max<size_t>(2, word.size() / 3) + 1;  // farther than this is no suggestion
  for (const auto& c : candidates) {
    const size_t d = EditDistance(word, c);
    if (d < best_d) {
      best_d = d;
      best = c;
    }
  }
  return best;
}

std::string JoinNames(const std::vector<std::string>& names, const std::string& separator) {
  std::string s;
  for (size_t i = 0; i < names.size(); ++i) s += (i ? separator : "") + names[i];
  return s;
}

void FailUnknownName(const std::string& what, const std::string& name, const std::vector<std::string>& available) {
  const std::string guess = DidYouMean(name, available);
  throw UnknownName(Str("unknown ", what, " '", name, "'", guess.empty() ? "" : "; did you mean '" + guess + "'?",
                        guess.empty() ? ". " : " ", "Available: ", available.empty() ? "none" : JoinNames(available),
                        "."));
}

}  // namespace g2p
