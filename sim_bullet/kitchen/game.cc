// The campaign: cuisines, unlocking, the branching story and feedback.
#include "sim_bullet/kitchen/game.h"

#include <algorithm>

#include "sim_bullet/kitchen/recipes.h"

namespace g2p::kitchen {

Campaign::Campaign(uint64_t seed) : rng_(seed, 0x6a3e) {
  cuisines_ = {
      {"home", "家常", "Home Kitchen", "自家厨房", {"kitchen_cleanup", "green_tea", "bagel_breakfast"}, 0},
      {"italian", "意大利菜", "Rome", "罗马", {"tomato_soup"}, 2},
      {"french", "法国菜", "Paris", "巴黎", {"wine_service"}, 3},
      {"mediterranean", "地中海菜", "Athens", "雅典", {"garden_salad"}, 4},
      {"chinese", "中国菜", "Shanghai", "上海", {"stir_fry", "noodle_soup"}, 5},
      {"mexican", "墨西哥菜", "Oaxaca", "瓦哈卡", {"salsa"}, 7},
  };
}

bool Campaign::unlocked(const std::string& cuisine) const {
  for (const auto& c : cuisines_)
    if (c.name == cuisine) return completed_ >= c.unlock_after;
  return false;
}

std::string Campaign::NextRecipe() {
  if (!last_recipe_.empty() && !last_success_ && retries_ < 1) {
    ++retries_;
    return last_recipe_;  // the story asks the player to try again
  }
  retries_ = 0;
  std::vector<std::string> open, fresh;
  const Cuisine* newest = nullptr;
  for (const auto& c : cuisines_)
    if (completed_ >= c.unlock_after) {
      newest = &c;
      for (const auto& r : c.recipes) open.push_back(r);
    }
  for (const auto& r : (last_success_ && newest ? newest->recipes : open))
    if (std::find(done_.begin(), done_.end(), r) == done_.end()) fresh.push_back(r);
  if (fresh.empty())
    for (const auto& r : open)
      if (std::find(done_.begin(), done_.end(), r) == done_.end()) fresh.push_back(r);
  if (!last_success_) {  // after a second failure: the recipe with the fewest subtasks
    std::sort(open.begin(), open.end(), [](const std::string& a, const std::string& b) {
      return FindRecipe(a).subtasks.size() < FindRecipe(b).subtasks.size();
    });
    return open.front();
  }
  const std::vector<std::string>& pool = fresh.empty() ? open : fresh;
  return pool[static_cast<size_t>(rng_.Integer(0, static_cast<int64_t>(pool.size())))];
}

std::vector<GameEvent> Campaign::Finish(const std::string& recipe, bool success, double seconds, uint32_t frame) {
  std::vector<GameEvent> events;
  last_recipe_ = recipe;
  last_success_ = success;
  const Recipe& r = FindRecipe(recipe);
  if (!success) {
    events.push_back({frame, GameEvent::kFeedback, "Not quite: the " + r.name + " is not finished. Try again!",
                      r.name_zh + "还没完成，再试一次！"});
    return events;
  }
  const int before = completed_;
  ++completed_;
  done_.push_back(recipe);
  const int points = 100 + std::max(0, 300 - static_cast<int>(seconds));  // faster is better
  score_ += points;
  events.push_back({frame, GameEvent::kFeedback,
                    "Well done! " + r.name + " served: +" + std::to_string(points) + " points.",
                    "做得好！" + r.name_zh + "完成：+" + std::to_string(points) + "分。"});
  for (const auto& c : cuisines_)
    if (before < c.unlock_after && completed_ >= c.unlock_after) {
      events.push_back({frame, GameEvent::kUnlock, c.region + " unlocked: " + c.name + " cuisine awaits.",
                        c.region_zh + "已解锁：" + c.name_zh + "等你来做。"});
      events.push_back({frame, GameEvent::kStory,
                        "A letter arrives from " + c.region + ": a guest there longs for a home-cooked meal.",
                        "一封来自" + c.region_zh + "的信：那里的客人想念家常饭菜。"});
    }
  return events;
}

GameEvent Campaign::Hint(const std::string& en, const std::string& zh, uint32_t frame) {
  return {frame, GameEvent::kFeedback, "Hint: " + en, "提示：" + zh};
}

}  // namespace g2p::kitchen
