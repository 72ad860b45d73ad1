// Table V (a), label quality of a hand-tracking stream, as docs/protocol.md defines it:
// dropouts/s (tracked → untracked transitions per hand per second), L/R flips (% of frames
// where the two tracks swap identity), hand coverage (% of frames with a hand inside the camera
// frustum that have a valid pose). Counts are kept so several recordings add up exactly.
#pragma once

#include "core/data/io/recording.h"

namespace g2p::analysis {

struct TrackingCounts {
  double hand_seconds = 0;  // Σ over hands of the recording's duration
  int64_t dropouts = 0;
  int64_t both_tracked = 0, flips = 0;     // frame pairs with both hands tracked, and those that swapped
  int64_t in_view = 0, in_view_valid = 0;  // hand-frames inside the frustum, and with a valid pose
  void Add(const TrackingCounts& o);
  double dropouts_per_s() const { return hand_seconds > 0 ? dropouts / hand_seconds : 0; }
  double flip_percent() const { return both_tracked ? 100.0 * flips / both_tracked : 0; }
  double coverage_percent() const { return in_view ? 100.0 * in_view_valid / in_view : 0; }
};

// "Inside the frustum" uses the true palm where the recording has /truth (an untracked frame's
// reported pose is stale), else the reported palm. A flip is a frame whose hands sit closer to
// the other hand's previous positions than to their own (both tracked, hands ≥ 10 cm apart).
TrackingCounts MeasureTracking(const Recording& r);

}  // namespace g2p::analysis
