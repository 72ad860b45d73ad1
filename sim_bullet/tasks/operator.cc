// A scripted demonstrator's habits.
#include "sim_bullet/tasks/operator.h"

#include <algorithm>
#include <cmath>

#include "core/util/check.h"
#include "core/util/registry.h"

namespace g2p::tasks {

const std::vector<std::string>& OperatorStyleNames() {
  static const std::vector<std::string> names = {"consistent", "diverse"};
  return names;
}

OperatorStyle ParseOperatorStyle(const std::string& name) {
  if (name == "consistent") return OperatorStyle::kConsistent;
  if (name == "diverse") return OperatorStyle::kDiverse;
  FailUnknownName("operator", name, OperatorStyleNames());
}

std::string Name(OperatorStyle s) {
  return s == OperatorStyle::kConsistent ? "consistent" : "diverse";
}

double Operator::Habit(double lo, double hi, double preferred) {
  G2P_CHECK(lo <= preferred && preferred <= hi, lo, preferred, hi);
  if (style_ == OperatorStyle::kDiverse) return rng_.Uniform(lo, hi);
  const double half = kJitter * (hi - lo);
  return std::clamp(preferred + rng_.Uniform(-half, half), lo, hi);
}

int64_t Operator::Habit(int64_t lo, int64_t hi, int64_t preferred) {
  G2P_CHECK(lo <= preferred && preferred < hi, lo, preferred, hi);
  if (style_ == OperatorStyle::kDiverse) return rng_.Integer(lo, hi);
  const double half = kJitter * static_cast<double>(hi - 1 - lo);
  const auto jittered = static_cast<int64_t>(std::lround(static_cast<double>(preferred) + rng_.Uniform(-half, half)));
  return std::clamp(jittered, lo, hi - 1);
}

bool Operator::Habit(bool preferred) {
  const bool coin = rng_.Bernoulli(0.5);
  return style_ == OperatorStyle::kDiverse ? coin : preferred;
}

}  // namespace g2p::tasks
