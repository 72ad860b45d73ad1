// One play session of the Project Kitchen replica: the campaign picks recipes, the kitchen is
// reset for each, a simulated player works through the subtasks while physics, liquids and a
// headset tracking model run, and everything is recorded at 30 Hz as g2p.recording/1 —
// including the simulator's truth (true palm poses, true contacts).
#pragma once

#include <cstdint>
#include <string>

#include "core/data/io/recording.h"

namespace g2p::kitchen {

struct SessionConfig {
  int player = 0;  // player index: with the seed, fixes the player's style
  uint64_t seed = 0;
  double minutes = 1.0;
  std::string layout;  // empty: chosen by seed and player
  std::string recipe;  // empty: the campaign's story picks; else this recipe, over and over
  int width = 224, height = 224;
  double vertical_fov_deg = 90.0;  // the head camera
};

Recording PlaySession(const SessionConfig& config);

}  // namespace g2p::kitchen
