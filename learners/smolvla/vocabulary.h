// The VLA's word-level vocabulary. SmolVLA tokenises the instruction with its VLM's tokenizer; no
// pre-trained tokenizer exists here, and the tasks' prompts are a few dozen words, so the
// vocabulary is the lower-cased words of the training instructions (ids 0 and 1 are <pad> and
// <unk>). It is part of the trained model: stored in the checkpoint as the learner's
// `vocabulary` key, so a loaded policy reads its instruction with the words it was trained on.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace g2p::smolvla {

inline constexpr int64_t kPadId = 0, kUnknownId = 1;

// Lower-cased runs of letters and digits; everything else separates words.
std::vector<std::string> Words(const std::string& text);

class Vocabulary {
 public:
  Vocabulary() = default;
  // Every distinct word of the texts, sorted, after <pad> and <unk>.
  static Vocabulary Build(const std::vector<std::string>& texts);
  // The words as Text() wrote them (space-separated, without the two special tokens).
  static Vocabulary FromText(const std::string& text);
  std::string Text() const;
  int64_t size() const { return 2 + static_cast<int64_t>(words_.size()); }
  // The instruction's ids; a word the training never saw is <unk>.
  std::vector<int64_t> Encode(const std::string& text) const;

 private:
  std::vector<std::string> words_;  // sorted
};

}  // namespace g2p::smolvla
