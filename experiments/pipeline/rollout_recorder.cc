// Rollouts into a demos file, in rollout order.
#include "experiments/pipeline/rollout_recorder.h"

#include <filesystem>
#include <utility>

#include "core/util/check.h"

namespace g2p::pipeline {

namespace {

// The writer would resume PATH.partial at its last commit; a recording starts over instead, since
// the eval counts its rollouts' results afresh.
const std::string& WithoutStalePartial(const std::string& path) {
  std::filesystem::remove(path + ".partial");
  return path;
}

}  // namespace

RolloutRecorder::RolloutRecorder(const std::string& path, const std::string& env_args)
    : writer_(WithoutStalePartial(path), env_args) {}

void RolloutRecorder::Add(int rollout, Demo&& demo) {
  std::lock_guard<std::mutex> lock(mutex_);
  G2P_CHECK(rollout >= next_ && !waiting_.count(rollout), "rollout ", rollout, " recorded twice");
  waiting_.emplace(rollout, std::move(demo));
  // Flushed per demo, so memory holds only the rollouts that finished out of order.
  for (auto it = waiting_.begin(); it != waiting_.end() && it->first == next_; it = waiting_.erase(it), ++next_) {
    writer_.Append(it->second);
    writer_.Commit(next_ + 1);
  }
}

void RolloutRecorder::Finish(int rollouts) {
  std::lock_guard<std::mutex> lock(mutex_);
  G2P_CHECK(next_ == rollouts && waiting_.empty(), next_, " of ", rollouts, " rollouts recorded");
  writer_.Finish();
}

}  // namespace g2p::pipeline
