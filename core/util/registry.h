// Registry<T>: a table of named entries (commands, tasks, backbones, learners) with the error a
// user sees for a wrong name: "unknown learner 'akt'; did you mean 'act'? Available: act, dp."
//
// Entries keep their registration order (help listings follow it). Self-registering entries (the
// learners' G2P_REGISTER_LEARNER) add themselves during static initialisation, so a registry is
// reached through a function-local static (`Learners()`), never a namespace-scope object.
#pragma once

#include <string>
#include <utility>
#include <vector>

#include "core/util/check.h"

namespace g2p {

// A name that is not in its table; the CLI turns it into a usage error (exit 2).
class UnknownName : public Error {
 public:
  using Error::Error;
};

// The closest of `candidates` to `word` by edit distance, or "" if none is close.
std::string DidYouMean(const std::string& word, const std::vector<std::string>& candidates);

// Throws UnknownName: "unknown WHAT 'NAME'; did you mean 'X'? Available: a, b, c."
[[noreturn]] void FailUnknownName(const std::string& what, const std::string& name,
                                  const std::vector<std::string>& available);

std::string JoinNames(const std::vector<std::string>& names, const std::string& separator = ", ");

template <typename Entry>
class Registry {
 public:
  explicit Registry(std::string what) : what_(std::move(what)) {}
  Registry(const Registry&) = delete;
  Registry& operator=(const Registry&) = delete;

  // Adds an entry; a second entry of the same name is a programming error.
  Entry& Add(const std::string& name, Entry entry) {
    G2P_CHECK(Find(name) == nullptr, what_, name);
    entries_.emplace_back(name, std::move(entry));
    return entries_.back().second;
  }
  const Entry* Find(const std::string& name) const {
    for (const auto& [n, e] : entries_)
      if (n == name) return &e;
    return nullptr;
  }
  const Entry& Get(const std::string& name) const {
    if (const Entry* e = Find(name)) return *e;
    FailUnknownName(what_, name, Names());
  }
  std::vector<std::string> Names() const {
    std::vector<std::string> names;
    for (const auto& [n, e] : entries_) names.push_back(n);
    return names;
  }
  const std::vector<std::pair<std::string, Entry>>& entries() const { return entries_; }
  const std::string& what() const { return what_; }

 private:
  std::string what_;
  std::vector<std::pair<std::string, Entry>> entries_;
};

}  // namespace g2p
