// The game layer of Project Kitchen (Sec. III-B): a campaign in which cuisines unlock by
// region after recipes are completed, a branching story that picks the next recipe from how
// the last one went, bilingual prompts, and real-time feedback (success, score, hints). All of
// it becomes GameEvents, recorded under /game.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "core/data/io/recording.h"
#include "core/random/rng.h"

namespace g2p::kitchen {

struct Cuisine {
  std::string name, name_zh, region, region_zh;
  std::vector<std::string> recipes;
  int unlock_after = 0;  // recipes completed before this cuisine opens
};

class Campaign {
 public:
  explicit Campaign(uint64_t seed);

  const std::vector<Cuisine>& cuisines() const { return cuisines_; }
  bool unlocked(const std::string& cuisine) const;
  int completed() const { return completed_; }
  int score() const { return score_; }

  // The story's next recipe: after a success, something new from the newest open cuisine
  // (or a random open one); after a failure, the same recipe again once, then an easier one.
  std::string NextRecipe();
  // A finished attempt: returns the feedback, unlock and story events it causes.
  std::vector<GameEvent> Finish(const std::string& recipe, bool success, double seconds, uint32_t frame);
  // A hint for a subtask that is taking long.
  static GameEvent Hint(const std::string& prompt_en, const std::string& prompt_zh, uint32_t frame);

 private:
  std::vector<Cuisine> cuisines_;
  Rng rng_;
  int completed_ = 0, score_ = 0;
  std::string last_recipe_;
  bool last_success_ = true;
  int retries_ = 0;
  std::vector<std::string> done_;
};

}  // namespace g2p::kitchen
