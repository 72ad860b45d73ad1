// When a stage counts as done: its folder holds a result.json that parses and names the stage —
// its kind and config hash — with a result. A folder in the stage's place without one (a result
// truncated or deleted by hand, a copy cut short) is damaged: it is set aside and the stage redone,
// never read as finished.
#pragma once

#include <ostream>
#include <string>

#include "experiments/registry/plan.h"

namespace g2p::registry {

enum class StageRecord { kAbsent, kDone, kDamaged };

// `why` (if given) says what is wrong with a damaged record, naming the file.
StageRecord InspectStage(const std::string& dir, const Stage& s, std::string* why = nullptr);
inline bool StageDone(const std::string& dir, const Stage& s) {
  return InspectStage(dir, s) == StageRecord::kDone;
}

// Moves a damaged stage folder to DIR.damaged (replacing an older one), so the stage can run into
// its place, and says so on `out`.
void SetAsideDamaged(const std::string& dir, const std::string& why, std::ostream& out);

}  // namespace g2p::registry
