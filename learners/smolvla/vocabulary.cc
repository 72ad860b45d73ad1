// The word-level vocabulary of the instructions.
#include "learners/smolvla/vocabulary.h"

#include <algorithm>
#include <cctype>
#include <set>
#include <sstream>

namespace g2p::smolvla {

std::vector<std::string> Words(const std::string& text) {
  std::vector<std::string> out;
  std::string word;
  for (const unsigned char c : text + " ") {
    if (std::isalnum(c)) {
      word += static_cast<char>(std::tolower(c));
    } else if (!word.empty()) {
      out.push_back(word);
      word.clear();
    }
  }
  return out;
}

Vocabulary Vocabulary::Build(const std::vector<std::string>& texts) {
  std::set<std::string> words;
  for (const std::string& t : texts)
    for (std::string& w : Words(t)) words.insert(std::move(w));
  Vocabulary v;
  v.words_.assign(words.begin(), words.end());
  return v;
}

Vocabulary Vocabulary::FromText(const std::string& text) {
  return Build({text});
}

std::string Vocabulary::Text() const {
  std::string s;
  for (const std::string& w : words_) s += (s.empty() ? "" : " ") + w;
  return s;
}

std::vector<int64_t> Vocabulary::Encode(const std::string& text) const {
  std::vector<int64_t> ids;
  for (const std::string& w : Words(text)) {
    const auto it = std::lower_bound(words_.begin(), words_.end(), w);
    ids.push_back(it != words_.end() && *it == w ? 2 + (it - words_.begin()) : kUnknownId);
  }
  return ids;
}

}  // namespace g2p::smolvla
