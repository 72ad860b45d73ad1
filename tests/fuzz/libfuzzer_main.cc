// The libFuzzer executable, one for every target: the environment's G2P_FUZZ_TARGET names the
// target (scripts/fuzz.sh sets it; `fuzz_replay list` lists them). A finding aborts, so libFuzzer
// keeps the input as a crash.
#include <cstdio>
#include <cstdlib>

#include "tests/fuzz/targets.h"

namespace {
const g2p::fuzz::Target* target = nullptr;
}

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  const char* name = std::getenv("G2P_FUZZ_TARGET");
  try {
    target = &g2p::fuzz::FindTarget(name ? name : "");
  } catch (const std::exception& e) {
    std::fprintf(stderr, "fuzz_readers: G2P_FUZZ_TARGET: %s\n", e.what());
    std::exit(2);
  }
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string finding = g2p::fuzz::RunOne(*target, data, size);
  if (!finding.empty()) {
    std::fprintf(stderr, "g2p fuzz %s: %s\n", target->name.c_str(), finding.c_str());
    std::abort();
  }
  return 0;
}
