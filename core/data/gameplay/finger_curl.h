// Finger curl from tracked hand joints alone (Sec. III-C: grasp intervals come from hand
// kinematics, not game events): per finger, the bending accumulated along its chain, i.e. the
// angle between the metacarpal and the distal bone, normalised by π/2 and averaged over the
// four fingers (the thumb's opposition varies too much between grips to help).
#pragma once

#include <cstdint>

namespace g2p {

// joints: 26 × 7 floats (position xyz, quaternion wxyz) in OpenXR order. Returns ≥ 0; an open
// hand is near 0, a fist above 1.
double FingerCurl(const float* joints);

}  // namespace g2p
