// The readers the fuzzers feed: each reads a file the way the commands read it (the same
// functions), and a reader must either return data that passed its validation or throw
// g2p::Error naming the file and what was wrong. Anything else — a crash, a sanitizer report, an
// exception of another type, a failed internal check ("check failed: …") — is a finding.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace g2p::fuzz {

struct Target {
  std::string name, extension;                  // the file the bytes are written to: NAME.EXTENSION
  void (*read)(const std::string& path);        // as the commands read it
  void (*write_seeds)(const std::string& dir);  // small valid files g2p's own writers make
};

const std::vector<Target>& Targets();               // every target: the data readers', then ExperimentTargets()
std::vector<Target> ExperimentTargets();            // the experiment file, the store's results, the feature cache
const Target& FindTarget(const std::string& name);  // throws naming the targets

// The bytes as a file read by the target: "" when the reader behaved, else what it did wrong;
// `refusal` (if given) receives the reader's error when it refused the input ("" if it read it).
std::string RunOne(const Target& t, const uint8_t* data, size_t size, std::string* refusal = nullptr);

}  // namespace g2p::fuzz
