// Ceres refinement of palm poses (Sec. III-C): a robust rigid fit of a per-recording canonical
// hand template (the joints that do not articulate: palm, wrist, the five metacarpal bases) to
// the tracked joints over a short window around a frame, on the quaternion manifold, with a
// smoothness term between neighbouring frames. It replaces the raw palm joint in Eq. 2.
#pragma once

#include <array>
#include <cstdint>

#include "core/io/recording.h"

namespace g2p {

struct PalmRefinementConfig {
  int window = 3;                 // frames on each side
  double huber_m = 0.005;         // robust loss scale on joint residuals
  double smooth_position = 0.02;  // weight of ‖p_k − p_k+1‖: weak, a reaching palm moves 1–2 cm a frame
  double smooth_rotation = 0.002;
  // The tracked palm orientation is itself an observation: its quaternion difference weighs as
  // if on a lever of this length (metres), against the joint residuals. Without it the fit's
  // rotation, from 7 nearly coplanar points 3 cm apart, is worse than the tracker's (measured).
  double orientation_lever = 0.06;
};

// The rigid joints of one hand in its palm frame, averaged over the recording's tracked frames.
struct HandTemplate {
  std::array<std::array<double, 3>, 7> points{};
  bool valid = false;
};
HandTemplate BuildHandTemplate(const HandStream& hand);

// The refined palm pose (position + quaternion wxyz) at frame t; the tracked palm joint when
// the hand is untracked there or the template is unusable.
std::array<double, 7> RefinePalm(const HandStream& hand, int64_t t, const HandTemplate& tmpl,
                                 const PalmRefinementConfig& config = {});

}  // namespace g2p
