#include "experiments/registry/stage_kinds.h"

#include <map>

namespace g2p::registry {

const Registry<StageKind>& StageKinds() {
  static Registry<StageKind> kinds("stage kind");
  static const bool filled = [] {
    kinds.Add("play", {4.0, false});
    kinds.Add("extract", {1.0, false});
    kinds.Add("features", {6.0, false});
    kinds.Add("pretrain", {1.0 / 900, false});
    kinds.Add("demos", {0.25, false});
    kinds.Add("train", {1.0 / 150, true});
    kinds.Add("eval", {0.3, true});
    kinds.Add("analyze", {1.0, false});
    kinds.Add("prior", {20.0, false});
    kinds.Add("probe", {0.01, false});
    return true;
  }();
  (void)filled;
  return kinds;
}

double DefaultRate(const std::string& key) {
  // ACT between its Target-Only and injected steps; Diffusion Policy samples 20× slower than ACT.
  static const std::map<std::string, double> per_learner = {
      {"train/act", 1.0 / 350}, {"train/diffusion", 1.0 / 1000}, {"train/smolvla", 1.0 / 350},
      {"eval/act", 0.1},        {"eval/diffusion", 2.0},         {"eval/smolvla", 0.2}};
  if (const auto it = per_learner.find(key); it != per_learner.end()) return it->second;
  if (const StageKind* k = StageKinds().Find(key)) return k->seconds_per_unit;
  return -1.0;
}

}  // namespace g2p::registry
