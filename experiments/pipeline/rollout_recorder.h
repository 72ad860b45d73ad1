// Rollouts recorded into a demos file (the robomimic layout of docs/formats.md), so a policy's
// failures can be read with the same tools as its training demos, replayed
// (`g2p eval --policy replay:FILE`) or trained on. Rollouts finish in any order on any thread; the
// file holds them in rollout order, demo_<i> for rollout i.
#pragma once

#include <map>
#include <mutex>
#include <string>

#include "core/data/io/demos.h"

namespace g2p::pipeline {

class RolloutRecorder {
 public:
  // A recording an interrupted eval left behind (PATH.partial) is started over: rollouts are
  // deterministic, so recording them again loses nothing.
  RolloutRecorder(const std::string& path, const std::string& env_args);
  // Thread-safe. A demo waits in memory until every earlier rollout has been written.
  void Add(int rollout, Demo&& demo);
  // Writes the file into place; every rollout 0 … n−1 must have been added.
  void Finish(int rollouts);

 private:
  std::mutex mutex_;
  DemosWriter writer_;
  std::map<int, Demo> waiting_;  // finished rollouts after the first one not yet written
  int next_ = 0;                 // the rollout written next
};

}  // namespace g2p::pipeline
