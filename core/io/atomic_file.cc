// Atomic file replacement via a temporary sibling and rename(2).
#include "core/io/atomic_file.h"

#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>

#include "core/util/check.h"

namespace g2p {

void WriteAtomically(const std::string& path, const std::function<void(const std::string&)>& write) {
  const std::string tmp = path + ".tmp." + std::to_string(::getpid());
  try {
    write(tmp);
  } catch (...) {
    std::remove(tmp.c_str());
    throw;
  }
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  if (ec) {
    std::remove(tmp.c_str());
    G2P_FAIL(path, ": cannot move the finished file into place: ", ec.message());
  }
}

void WriteTextAtomically(const std::string& path, const std::string& text) {
  WriteAtomically(path, [&](const std::string& tmp) {
    std::ofstream out(tmp, std::ios::binary);
    out << text;
    out.close();
    if (!out) G2P_FAIL(path, ": cannot write (", text.size(), " bytes)");
  });
}

}  // namespace g2p

namespace g2p {

void RefuseOverwritingInputs(const std::vector<std::string>& outputs, const std::vector<std::string>& inputs) {
  namespace fs = std::filesystem;
  std::error_code ec;
  for (const std::string& out : outputs) {
    const fs::path parent = fs::absolute(fs::path(out)).parent_path();
    for (const std::string& in : inputs) {
      if (!fs::exists(in, ec)) continue;
      if (fs::exists(out, ec) && fs::equivalent(out, in, ec))
        G2P_FAIL(out, " is also an input (", in, "): refusing to write over it; name another output");
      if (fs::is_directory(in, ec))
        for (fs::path p = parent; !p.empty() && p != p.root_path(); p = p.parent_path())
          if (fs::exists(p, ec) && fs::equivalent(p, in, ec))
            G2P_FAIL(out, " lies inside the input folder ", in, ": refusing to write into it; name another output");
    }
  }
}

}  // namespace g2p
