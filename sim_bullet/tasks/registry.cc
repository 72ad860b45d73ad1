// Every task replica, in the order `g2p eval --help` lists them.
#include "sim_bullet/tasks/task.h"

namespace g2p::tasks {

std::vector<std::unique_ptr<TaskSpec>> AllTasks() {
  std::vector<std::unique_ptr<TaskSpec>> t = LiberoGoalTasks();
  for (auto& p : PrimitiveTasks()) t.push_back(std::move(p));
  return t;
}

const std::vector<std::unique_ptr<TaskSpec>>& Tasks() {
  static const std::vector<std::unique_ptr<TaskSpec>> all = AllTasks();
  return all;
}

std::vector<std::string> TaskNames() {
  std::vector<std::string> names;
  for (const auto& t : Tasks()) names.push_back(t->name());
  return names;
}

}  // namespace g2p::tasks
