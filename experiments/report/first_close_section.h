// The report's "Where the hand first closes" table: per entry (seeds pooled), how the hand's place
// at the first close command follows the task object's place at the first step, beside the
// scripted demos the entry trained on (core/data/analysis/first_close.h).
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "core/data/analysis/first_close.h"

namespace g2p::report {

struct CloseEntry {
  std::string learner, method, task;  // method "" for the demos' own row
  int demos = 0;
  std::vector<std::optional<analysis::CloseEvent>> events;
};

// The first `first` demos of a demos file, each one's first close on object `object_index`
// (the file's nearest-at-close object when < 0).
std::vector<std::optional<analysis::CloseEvent>> DemoCloses(const std::string& path, int first, int object_index);

// Markdown (and HTML into *html); "" when no entry has events.
std::string FirstCloseMarkdown(const std::vector<CloseEntry>& entries, std::string* html);

}  // namespace g2p::report
