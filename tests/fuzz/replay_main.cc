// fuzz_replay: every target's seeds and kept inputs run through it without libFuzzer, so an
// ordinary build (any compiler) replays what fuzzing found.
//   fuzz_replay seeds DIR             writes each target's seed files into DIR/TARGET/
//   fuzz_replay run TARGET PATH...    runs each file (or every file of each folder) through TARGET
// Exit 0 when every input was read or refused as it should be, 1 otherwise (each finding printed).
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include "core/util/check.h"
#include "tests/fuzz/targets.h"

namespace fs = std::filesystem;

int main(int argc, char** argv) {
  const std::vector<std::string> args(argv + 1, argv + argc);
  try {
    if (args.size() == 2 && args[0] == "seeds") {
      for (const auto& t : g2p::fuzz::Targets()) {
        fs::create_directories(args[1] + "/" + t.name);
        t.write_seeds(args[1] + "/" + t.name);
      }
      return 0;
    }
    if (args.size() < 3 || args[0] != "run") {
      std::fprintf(stderr, "usage: fuzz_replay seeds DIR | fuzz_replay run TARGET PATH...\n");
      return 2;
    }
    const g2p::fuzz::Target& target = g2p::fuzz::FindTarget(args[1]);
    std::vector<fs::path> files;
    for (size_t i = 2; i < args.size(); ++i) {
      if (!fs::is_directory(args[i])) {
        files.emplace_back(args[i]);
        continue;
      }
      for (const auto& e : fs::recursive_directory_iterator(args[i]))
        if (e.is_regular_file()) files.push_back(e.path());
    }
    int findings = 0;
    for (const fs::path& f : files) {
      std::ifstream in(f, std::ios::binary);
      const std::vector<uint8_t> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
      const std::string finding = g2p::fuzz::RunOne(target, bytes.data(), bytes.size());
      if (!finding.empty()) std::printf("FAIL %s %s: %s\n", args[1].c_str(), f.c_str(), finding.c_str()), ++findings;
    }
    std::printf("%s: %zu inputs, %d findings\n", args[1].c_str(), files.size(), findings);
    return findings == 0 ? 0 : 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "fuzz_replay: %s\n", e.what());
    return 1;
  }
}
