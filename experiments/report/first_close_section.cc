#include "experiments/report/first_close_section.h"

#include "core/util/check.h"

namespace g2p::report {

std::vector<std::optional<analysis::CloseEvent>> DemoCloses(const std::string& path, int first, int object_index) {
  DemosFile f = ReadDemos(path, /*images=*/false);
  if (static_cast<int>(f.demos.size()) < first)
    G2P_FAIL(path, ": holds ", f.demos.size(), " demos, the training used the first ", first);
  f.demos.resize(first);
  const int object = object_index >= 0 ? object_index : analysis::NearestObjectAtClose(f.demos, path);
  std::vector<std::optional<analysis::CloseEvent>> out;
  for (size_t i = 0; i < f.demos.size(); ++i)
    out.push_back(analysis::FirstClose(f.demos[i], object, Str(path, " demo_", i)));
  return out;
}

std::string FirstCloseMarkdown(const std::vector<CloseEntry>& entries, std::string* html) {
  std::string md, rows;
  for (const CloseEntry& e : entries) {
    if (e.events.empty()) continue;
    const analysis::CloseSummary s = analysis::Summarise(e.events);
    const std::vector<std::string> cells = {e.learner,
                                            std::to_string(e.demos),
                                            e.method.empty() ? "the scripted demos" : e.method,
                                            e.task,
                                            Str(s.closed, "/", s.rollouts),
                                            analysis::FollowText(s.position[0]),
                                            analysis::FollowText(s.position[1]),
                                            analysis::ResidualText(s),
                                            analysis::FollowText(s.turn)};
    md += "|";
    rows += "<tr>";
    for (const std::string& c : cells) md += " " + c + " |", rows += "<td>" + c + "</td>";
    md += "\n";
    rows += "</tr>\n";
  }
  if (md.empty()) return "";
  const std::vector<std::string> head = {"learner",
                                         "demos",
                                         "method",
                                         "task",
                                         "closed",
                                         "x: slope (r [95 % CI])",
                                         "y: slope (r [95 % CI])",
                                         "residual x / y (mm)",
                                         "turn: slope (r [95 % CI])"};
  std::string top = "|", rule = "|";
  *html = "<table>\n<tr>";
  for (const std::string& h : head) top += " " + h + " |", rule += "---|", *html += "<th>" + h + "</th>";
  *html += "</tr>\n" + rows + "</table>\n";
  return top + "\n" + rule + "\n" + md;
}

}  // namespace g2p::report
