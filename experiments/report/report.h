// Reports of an experiment in the results store: its table in the paper's layout with our
// numbers beside the paper's (mean ± std over seeds), every method difference the paper claims
// with a 95 % paired bootstrap interval and a verdict, failures with their messages, bar charts
// and learning curves; as Markdown, CSV or one self-contained HTML page.
#pragma once

#include <string>
#include <vector>

namespace g2p::report {

// A difference the paper claims, measured on our cells.
struct Claim {
  std::string learner, what;  // what: "ours − target_only", …
  int demos = 0;
  std::string task;                 // or "all" (pooled over tasks)
  double ours = 0, lo = 0, hi = 0;  // points, with the 95 % interval
  double paper = 0;
  bool paper_known = false;
  int pairs = 0;
  std::string verdict;  // reproduced, not reproduced, inconclusive
};

// The paired bootstrap: the mean of a − b over paired rollouts (same seed, same task instance),
// resampling the pairs; returns (mean, 2.5 %, 97.5 %) in the units of a and b.
struct Interval {
  double mean = 0, lo = 0, hi = 0;
};
Interval PairedBootstrap(const std::vector<double>& a, const std::vector<double>& b, int resamples = 2000,
                         uint64_t seed = 0);

// "reproduced" when the interval excludes 0 on the paper's side, "not reproduced" when it
// excludes 0 on the other side, else "inconclusive". A claimed non-difference (|paper| < 3
// points, "Scratch ≈ Target-Only") is reproduced when the interval holds 0 within ±10 points.
std::string Verdict(double paper, const Interval& ours_points);

struct Written {
  std::string markdown, html, csv;  // markdown: the text; html, csv: the files' paths
};
// Writes OUT_DIR/{report.md, report.csv, report.html, success.png, curves.png}.
Written WriteReport(const std::string& store, const std::string& experiment, const std::string& out_dir);

}  // namespace g2p::report
