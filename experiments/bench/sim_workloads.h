// `g2p bench sim`: the task replicas' speed on one core (the target: ≥ 500 control steps/s, docs/protocol.md).
//   control_steps_per_s_per_core  20-Hz control steps per second of one rollout on one thread,
//                                 each with 6 physics steps, both 128×128 camera renders and
//                                 the observation (the scripted policy acting), per task and
//                                 the mean over tasks.
#pragma once

#include <map>
#include <string>

namespace g2p::bench {

struct SimResults {
  std::map<std::string, double> per_task;
  double control_steps_per_s_per_core = 0;
};

SimResults RunSimWorkloads(double min_seconds);
std::string ToJson(const SimResults& r);
std::string ToTable(const SimResults& r);

}  // namespace g2p::bench
