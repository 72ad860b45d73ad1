// fuzz_replay: every target's seeds and kept inputs run through it without libFuzzer, so an
// ordinary build (any compiler) replays what fuzzing found.
//   fuzz_replay seeds DIR             writes each target's seed files into DIR/TARGET/
//   fuzz_replay run TARGET PATH...    runs each file (or every file of each folder) through TARGET
//   fuzz_replay accept TARGET PATH... the same, and a refusal fails too (for the seeds)
//   fuzz_replay list                  the targets' names, one a line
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

// Every file named, or every file of each folder named.
std::vector<fs::path> FilesOf(const std::vector<std::string>& paths) {
  std::vector<fs::path> files;
  for (const std::string& p : paths) {
    if (!fs::is_directory(p)) {
      files.emplace_back(p);
      continue;
    }
    for (const auto& e : fs::recursive_directory_iterator(p))
      if (e.is_regular_file()) files.push_back(e.path());
  }
  return files;
}

// Runs the inputs through the target; with `accept`, a refusal is a finding too (a seed the
// reader refuses exercises nothing beyond its first check).
int Replay(const std::string& name, const std::vector<fs::path>& files, bool accept) {
  const g2p::fuzz::Target& target = g2p::fuzz::FindTarget(name);
  int findings = 0, refused = 0;
  for (const fs::path& f : files) {
    std::ifstream in(f, std::ios::binary);
    const std::vector<uint8_t> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    std::string refusal;
    std::string finding = g2p::fuzz::RunOne(target, bytes.data(), bytes.size(), &refusal);
    refused += !refusal.empty();
    if (finding.empty() && accept && !refusal.empty()) finding = "a seed was refused: " + refusal;
    if (!finding.empty()) std::printf("FAIL %s %s: %s\n", name.c_str(), f.c_str(), finding.c_str()), ++findings;
  }
  std::printf("%s: %zu inputs, %d refused, %d findings\n", name.c_str(), files.size(), refused, findings);
  return findings == 0 ? 0 : 1;
}

int main(int argc, char** argv) {
  const std::vector<std::string> args(argv + 1, argv + argc);
  try {
    if (args.size() == 1 && args[0] == "list") {
      for (const auto& t : g2p::fuzz::Targets()) std::printf("%s\n", t.name.c_str());
      return 0;
    }
    if (args.size() == 2 && args[0] == "seeds") {
      for (const auto& t : g2p::fuzz::Targets()) {
        fs::create_directories(args[1] + "/" + t.name);
        t.write_seeds(args[1] + "/" + t.name);
      }
      return 0;
    }
    if (args.size() >= 3 && (args[0] == "run" || args[0] == "accept"))
      return Replay(args[1], FilesOf({args.begin() + 2, args.end()}), args[0] == "accept");
    std::fprintf(stderr, "usage: fuzz_replay seeds DIR | fuzz_replay run|accept TARGET PATH... | fuzz_replay list\n");
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "fuzz_replay: %s\n", e.what());
    return 1;
  }
}
