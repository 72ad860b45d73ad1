// The program's version and the git commit it was built from.
#pragma once

namespace g2p::cli {
const char* Version();
const char* GitHash();
}  // namespace g2p::cli
