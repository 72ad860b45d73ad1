// A scripted demonstrator's habits. A plan makes two kinds of choice: those that follow what the
// cameras and proprioception show (the cream cheese's yaw, where the bowl stands), which the plan
// computes from the scene, and free ones no observation reveals (where along a round bottle's
// neck to hold it, how high to approach, which way the carry bends). A human teleoperator makes
// the free ones by habit, nearly the same way every demo; drawing them anew each demo gives a
// learner from few demos timings and paths it cannot predict from what it sees.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "core/random/rng.h"

namespace g2p::tasks {

enum class OperatorStyle {
  kConsistent,  // one operator's habit: a preferred value with a little jitter
  kDiverse,     // a fresh uniform draw over the whole range each demo
};

OperatorStyle ParseOperatorStyle(const std::string& name);  // "consistent" | "diverse"; throws naming both
std::string Name(OperatorStyle s);
const std::vector<std::string>& OperatorStyleNames();

class Operator {
 public:
  // The consistent operator's jitter: this fraction of a choice's range either side of its habit.
  static constexpr double kJitter = 0.1;

  Operator(OperatorStyle style, Rng& rng) : style_(style), rng_(rng) {}

  // A free choice in [lo, hi]: the habit `preferred` ± kJitter of the range (consistent), or
  // uniform over [lo, hi] (diverse). One draw either way, so the rest of the plan's stream stays put.
  double Habit(double lo, double hi, double preferred);
  // Likewise over the integers [lo, hi) (diverse: rng.Integer(lo, hi)).
  int64_t Habit(int64_t lo, int64_t hi, int64_t preferred);
  // A free either-or: `preferred` (consistent), or a fair coin (diverse).
  bool Habit(bool preferred);
  // Not a habit: noise of execution, the same for both styles.
  Rng& rng() { return rng_; }
  OperatorStyle style() const { return style_; }

 private:
  OperatorStyle style_;
  Rng& rng_;
};

}  // namespace g2p::tasks
