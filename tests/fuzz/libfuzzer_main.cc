// One libFuzzer target (the build defines G2P_FUZZ_TARGET, e.g. "npy"): a finding aborts, so
// libFuzzer keeps the input as a crash.
#include <cstdio>
#include <cstdlib>

#include "tests/fuzz/targets.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static const g2p::fuzz::Target& target = g2p::fuzz::FindTarget(G2P_FUZZ_TARGET);
  const std::string finding = g2p::fuzz::RunOne(target, data, size);
  if (!finding.empty()) {
    std::fprintf(stderr, "g2p fuzz %s: %s\n", G2P_FUZZ_TARGET, finding.c_str());
    std::abort();
  }
  return 0;
}
