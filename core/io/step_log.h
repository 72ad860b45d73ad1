// A training run's JSONL log, one object per optimiser step ({"step": N, …}). Opened for a run
// that starts at `start`: a resumed run drops the lines past its checkpoint (written before a
// kill and redone now), so the log holds every step exactly once.
#pragma once

#include <cstdint>
#include <fstream>
#include <string>

namespace g2p {

std::ofstream OpenStepLog(const std::string& path, int64_t start);

}  // namespace g2p
