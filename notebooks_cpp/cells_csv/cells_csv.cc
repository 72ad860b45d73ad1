// One row per evaluation rollout of an experiment in the results store, as tidy CSV for plotting
// in any tool (one row = one observation: a cell's rollout and its outcome).
//   build/g2p_cells_csv runs/table3 > table3_rollouts.csv
// Reads only runs/NAME/experiment.json and the cells' result.json (docs/formats.md).
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>

#include "notebooks_cpp/store_index.h"

int main(int argc, char** argv) {
  const nlohmann::json index = ReadIndexOrExit(argc, argv);
  const std::filesystem::path dir = argv[1];
  std::printf("experiment,task,learner,variant,method,demos,seed,rollout,instance_seed,success,steps\n");
  for (const auto& c : index["cells"]) {
    std::ifstream in(dir / "cells" / c["path"].get<std::string>() / "result.json");
    const auto r = nlohmann::json::parse(in, nullptr, false);
    if (!r.is_object() || !r.contains("metrics")) continue;  // not finished: no rollouts to list
    int i = 0;
    for (const auto& p : r["metrics"]["per_rollout"])
      std::cout << index["name"].get<std::string>() << "," << c["task"].get<std::string>() << ","
                << c["learner"].get<std::string>() << "," << c["variant"].get<std::string>() << ","
                << c["method"].get<std::string>() << "," << c["demos"] << "," << c["seed"] << "," << i++ << ","
                << p["seed"] << "," << (p["success"].get<bool>() ? 1 : 0) << "," << p["steps"] << "\n";
  }
  return 0;
}
