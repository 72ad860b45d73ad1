// Gameplay-driven segmentation from prompts, predicates and grasp events.
#include "core/data/gameplay/segment.h"

#include <fstream>
#include <sstream>

#include "core/io/atomic_file.h"
#include "core/util/check.h"
#include "core/util/text.h"

namespace g2p {
namespace {

std::string Quoted(const std::string& s) {  // RFC 4180: double the quotes
  std::string q = "\"";
  for (char c : s) q += c == '"' ? std::string("\"\"") : std::string(1, c);
  return q + "\"";
}

}  // namespace

std::vector<Segment> SegmentRecording(const Recording& r, const PrimitiveLookup& primitive) {
  const std::vector<std::string> recipes = Split(r.recipe, ',');
  std::vector<Segment> out;
  int recipe = -1, previous = -1;
  for (const GameEvent& e : r.game) {
    if (e.kind != GameEvent::kPrompt) continue;
    const int k = r.subtask[e.frame];
    if (k == 0 || k <= previous) ++recipe;  // subtask numbering restarts with each recipe
    previous = k;
    Segment s;
    s.start = e.frame;
    s.recipe = recipe >= 0 && recipe < static_cast<int>(recipes.size()) ? recipes[recipe] : "";
    s.subtask = k;
    s.primitive = s.recipe.empty() ? "unknown" : primitive(s.recipe, k);
    s.prompt_en = e.en;
    s.prompt_zh = e.zh;
    if (!out.empty()) out.back().end = e.frame - 1;
    out.push_back(s);
  }
  if (!out.empty()) out.back().end = static_cast<uint32_t>(r.frames() - 1);
  for (Segment& s : out) {
    for (const SubtaskDone& d : r.done)
      if (d.subtask == s.subtask && d.frame >= s.start && d.frame <= s.end) {
        s.predicate = d.predicate;
        s.success = d.success;
        s.success_frame = d.frame;
        break;
      }
    for (const GraspEvent& g : r.events)
      if (g.frame >= s.start && g.frame <= s.end) s.anchors.push_back(g);
  }
  return out;
}

void WriteSegmentsCsv(const std::string& path, const std::string& recording, const std::vector<Segment>& segments) {
  WriteAtomically(path, [&](const std::string& tmp) {
    std::ofstream out(tmp);
    if (!out) G2P_FAIL(path, ": cannot open for writing");
    out << "recording,segment,start_frame,end_frame,recipe,subtask,primitive,predicate,success,success_frame,anchors,"
           "prompt_en,prompt_zh\n";
    static const char* kPredicates[] = {"spatial", "count", "volume"};
    for (size_t i = 0; i < segments.size(); ++i) {
      const Segment& s = segments[i];
      std::string anchors;                     // "g:frame:hand:object" / "r:…", ';'-separated
      for (const GraspEvent& g : s.anchors) {  // appends, not a chain of temporaries
        if (!anchors.empty()) anchors += ';';
        anchors += g.kind == 0 ? "g:" : "r:";
        anchors += std::to_string(g.frame);
        anchors += ':';
        anchors += std::to_string(g.hand);
        anchors += ':';
        anchors += std::to_string(g.object);
      }
      out << Quoted(recording) << ',' << i << ',' << s.start << ',' << s.end << ',' << Quoted(s.recipe) << ','
          << s.subtask << ',' << s.primitive << ',' << (s.predicate >= 0 ? kPredicates[s.predicate] : "none") << ','
          << (s.success ? 1 : 0) << ',' << s.success_frame << ',' << Quoted(anchors) << ',' << Quoted(s.prompt_en)
          << ',' << Quoted(s.prompt_zh) << '\n';
    }
    if (!out) G2P_FAIL(path, ": write failed");
  });
}

}  // namespace g2p
