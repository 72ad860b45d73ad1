// What the learner tests share: a per-process scratch directory and a tiny training set.
#pragma once

#include <unistd.h>

#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include "learners/policy/learner.h"
#include "tests/testing/demos.h"

namespace g2p::testing {

// TMP/g2p_<suite>_<pid>/name (the directory is created).
inline std::string ScratchPath(const std::string& suite, const std::string& name) {
  const std::filesystem::path dir =
      std::filesystem::temp_directory_path() / ("g2p_" + suite + "_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  return (dir / name).string();
}

// Sets each key on `l` (a test's small model: widths, steps, batch).
inline void SetKeys(learners::Learner& l, const std::vector<std::pair<std::string, std::string>>& keys) {
  for (const auto& [key, value] : keys) l.config().Set(key, value);
}

// `demos` demos of 16 steps with 16-pixel images, as bowl_on_plate's.
inline learners::TrainSet TinyTrainSet(int demos) {
  learners::TrainSet s;
  s.task = "bowl_on_plate";
  s.instruction = "put the bowl on the plate";
  s.demos = SmallDemos(demos, 16, 16).demos;
  return s;
}

}  // namespace g2p::testing
