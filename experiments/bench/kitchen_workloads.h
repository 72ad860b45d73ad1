// `g2p bench kitchen`: the Project Kitchen replica's speed on this machine.
//   play_realtime_factor  simulated seconds of play per wall second, sessions in parallel, no
//                         rendering and no file writing (the target: ≥ 120×, docs/protocol.md);
//   render_fps_128        frames/s re-rendering recorded egocentric frames of the real kitchen
//                         at 128×128 (RGB + depth + mask), frames in parallel (bar: ≥ 1,000).
#pragma once

#include <string>

namespace g2p::bench {

struct KitchenResults {
  double play_realtime_factor = 0, render_fps_128 = 0;
  int threads = 0;
};

KitchenResults RunKitchenWorkloads(double min_seconds);
std::string ToJson(const KitchenResults& r);
std::string ToTable(const KitchenResults& r);

}  // namespace g2p::bench
