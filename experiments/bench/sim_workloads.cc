// The task-replica benchmark (see sim_workloads.h).
#include "experiments/bench/sim_workloads.h"

#include <chrono>
#include <nlohmann/json.hpp>
#include <sstream>

#include "core/parallel/parallel.h"
#include "sim_bullet/tasks/demonstrator.h"

namespace g2p::bench {

SimResults RunSimWorkloads(double min_seconds) {
  SimResults out;
  const ThreadLimit one_core(1);  // per core, by definition: nothing of a rollout runs in parallel
  double sum = 0;
  for (const auto& task : tasks::Tasks()) {
    int64_t steps = 0;
    double wall = 0;
    for (uint64_t seed = 0; wall < min_seconds / tasks::Tasks().size() || seed < 2; ++seed) {
      tasks::TaskInstance env(*task, 500 + seed);
      tasks::ScriptedDemonstrator policy(env, 500 + seed);
      const auto start = std::chrono::steady_clock::now();
      tasks::Observation obs = env.Observe(true);
      for (int t = 0; t < task->horizon() && !env.success(); ++t) {
        env.Step(policy.Act(obs));
        obs = env.Observe(true);
        ++steps;
      }
      wall += std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    }
    out.per_task[task->name()] = steps / wall;
    sum += steps / wall;
  }
  out.control_steps_per_s_per_core = sum / out.per_task.size();
  return out;
}

std::string ToJson(const SimResults& r) {
  nlohmann::json j = {{"control_steps_per_s_per_core", r.control_steps_per_s_per_core}};
  for (const auto& [task, v] : r.per_task) j["per_task"][task] = v;
  return j.dump();
}

std::string ToTable(const SimResults& r) {
  std::ostringstream os;
  os.precision(0);
  os << std::fixed << "g2p bench sim (1 thread: physics + two 128×128 renders + observation per step)\n";
  for (const auto& [task, v] : r.per_task)
    os << "  " << task << std::string(20 - task.size(), ' ') << v << "  steps/s\n";
  os << "  control_steps_per_s_per_core  " << r.control_steps_per_s_per_core << "\n";
  return os.str();
}

}  // namespace g2p::bench
