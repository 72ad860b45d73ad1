// Gameplay-driven segmentation (Sec. III-B): the game's own logic cuts the stream. Each recipe
// subtask is a segment from its prompt to the next one; its success label comes from the
// predicate the game evaluated (/progress/done), and the grasp/release events inside it are
// its interaction anchors. The primitive of a subtask is the game's knowledge, asked through
// a lookup, so this stays free of any simulator.
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "core/data/io/recording.h"

namespace g2p {

struct Segment {
  uint32_t start = 0, end = 0;  // frames, inclusive
  std::string recipe;
  int subtask = 0;
  std::string primitive;  // pick_place, pour, tool_use (or "unknown")
  int predicate = -1;     // 0 spatial, 1 count, 2 volume; −1 if the game logged none
  bool success = false;
  uint32_t success_frame = 0;
  std::vector<GraspEvent> anchors;  // grasps and releases inside the segment
  std::string prompt_en, prompt_zh;
};

using PrimitiveLookup = std::function<std::string(const std::string& recipe, int subtask)>;

std::vector<Segment> SegmentRecording(const Recording& r, const PrimitiveLookup& primitive);

// CSV, one row per segment, written atomically.
void WriteSegmentsCsv(const std::string& path, const std::string& recording, const std::vector<Segment>& segments);

}  // namespace g2p
