// What both store readers start from: an experiment's index, runs/NAME/experiment.json
// (docs/formats.md), or a message and exit status 1 when the folder holds none.
#pragma once

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

inline nlohmann::json ReadIndexOrExit(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: %s runs/NAME\n", argv[0]);
    std::exit(2);
  }
  std::ifstream in(std::filesystem::path(argv[1]) / "experiment.json");
  auto index = nlohmann::json::parse(in, nullptr, false);
  if (!index.is_object() || !index.contains("cells")) {
    std::fprintf(stderr, "%s: no experiment.json with cells (expected a folder of g2p run's store)\n", argv[1]);
    std::exit(1);
  }
  return index;
}
