// The training curves of every finished cell of an experiment as tidy CSV (a row per logged
// step: the cell, the step and every loss term the learner logged).
//   build/g2p_learning_curves runs/quick > quick_curves.csv
// Reads runs/NAME/experiment.json and each cell's train/train.jsonl (docs/formats.md).
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>

#include "notebooks_cpp/store_index.h"

int main(int argc, char** argv) {
  const nlohmann::json index = ReadIndexOrExit(argc, argv);
  const std::filesystem::path dir = argv[1];
  std::printf("task,learner,variant,demos,seed,step,term,value\n");
  for (const auto& c : index["cells"]) {
    std::ifstream log(dir / "cells" / c["path"].get<std::string>() / "train" / "train.jsonl");
    for (std::string line; std::getline(log, line);) {
      const auto j = nlohmann::json::parse(line, nullptr, false);
      if (!j.is_object() || !j.contains("step")) continue;
      for (const auto& [term, value] : j.items())
        if (term != "step" && value.is_number())
          std::cout << c["task"].get<std::string>() << "," << c["learner"].get<std::string>() << ","
                    << c["variant"].get<std::string>() << "," << c["demos"] << "," << c["seed"] << "," << j["step"]
                    << "," << term << "," << value.get<double>() << "\n";
    }
  }
  return 0;
}
