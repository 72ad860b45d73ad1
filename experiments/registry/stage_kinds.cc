#include "experiments/registry/stage_kinds.h"

#include <map>

#include "core/util/check.h"

namespace g2p::registry {

const std::vector<StageKind>& StageKinds() {
  static const std::vector<StageKind> kinds = {
      {"play", 4.0, false, "minute of play"},
      {"extract", 1.0, false, "minute of play"},
      {"features", 6.0, false, "minute of play"},
      {"pretrain", 1.0 / 900, false, "sample"},
      {"demos", 0.25, false, "demo"},
      {"train", 1.0 / 150, true, "sample"},
      {"eval", 0.3, true, "rollout"},
      {"analyze", 1.0, false, "minute of play"},
      {"probe", 0.01, false, "step"},
  };
  return kinds;
}

const StageKind& FindStageKind(const std::string& name) {
  std::string names;
  for (const StageKind& k : StageKinds()) {
    if (k.name == name) return k;
    names += (names.empty() ? "" : ", ") + k.name;
  }
  G2P_FAIL("no stage kind '", name, "' (kinds: ", names, ")");
}

double DefaultRate(const std::string& key) {
  // ACT between its Target-Only and injected steps; Diffusion Policy samples 20× slower than ACT.
  static const std::map<std::string, double> per_learner = {
      {"train/act", 1.0 / 350}, {"train/diffusion", 1.0 / 1000}, {"train/smolvla", 1.0 / 350},
      {"eval/act", 0.1},        {"eval/diffusion", 2.0},         {"eval/smolvla", 0.2}};
  if (const auto it = per_learner.find(key); it != per_learner.end()) return it->second;
  for (const StageKind& k : StageKinds())
    if (k.name == key) return k.seconds_per_unit;
  return -1.0;
}

}  // namespace g2p::registry
