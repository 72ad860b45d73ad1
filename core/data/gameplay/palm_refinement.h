// Ceres refinement of palm poses (Sec. III-C): the palm pose at a frame, fitted to the tracked
// joints of a short window around it under the headset's noise model.
//
// The model. The joints that do not articulate (palm, wrist, the five metacarpal bases) form a
// rigid body: a per-recording template in the palm frame. Over the window the palm turns with a
// constant angular velocity (R_k = Exp(ω·(k − t))·R_t) and its position is free per frame. Every
// rigid joint's position is an observation, and so is the orientation of the two joints whose
// orientation is rigid too (palm and wrist); each is independent per joint and frame with the
// spreads the template measures from the recording itself. Huber losses (3σ) keep a glitch, such
// as the tracker's frames at a dropout's edge, from pulling the fit.
//
// Why this shape (measured on play recordings against /truth, docs/labels.md): at a grasp's contact the
// hand stops and leaves again within ±3 frames (4 mm/frame² of acceleration), so a constant-velocity
// model of the position over any window, or of the rotation beyond ±1 frame, fits the motion worse
// than it averages the noise. What it removes is the per-joint jitter (the rotation error halves);
// an error shared by all joints of a frame (the headset's drift) is indistinguishable from motion
// of the hand and stays, so the position gains only the jitter's part.
#pragma once

#include <array>
#include <cstdint>

#include "core/data/io/recording.h"

namespace g2p {

struct PalmRefinementConfig {
  int window = 1;             // tracked frames on each side of the refined one (see above)
  double huber_sigmas = 3.0;  // residuals beyond this many spreads count linearly
};

// The rigid joints of one hand in its palm frame, averaged over the recording's tracked frames,
// with the tracker's measured noise.
struct HandTemplate {
  std::array<std::array<double, 3>, 7> points{};
  std::array<double, 4> wrist_in_palm{1, 0, 0, 0};  // the wrist's orientation in the palm frame, wxyz
  double position_sigma = 0;                        // per-axis spread of one joint's position, metres
  double rotation_sigma = 0;                        // per-axis spread of one joint's orientation, radians
  bool valid = false;
};
HandTemplate BuildHandTemplate(const HandStream& hand);

// The refined palm pose (position + quaternion wxyz) at frame t; the tracked palm joint when
// the hand is untracked there or the template is unusable.
std::array<double, 7> RefinePalm(const HandStream& hand, int64_t t, const HandTemplate& tmpl,
                                 const PalmRefinementConfig& config = {});

}  // namespace g2p
