// `g2p bench render`: frames per second of the rasteriser on a kitchen-sized scene (room,
// counters, cabinet, shelves and a dozen vessels and boxes, ~6k triangles) seen from a head
// camera that sweeps across it, one frame per task in parallel. Keys render_fps_128 and
// render_fps_224 (RGB + depth + mask at 128×128 and 224×224) plus threads. The kitchen replica
// will replace the stand-in scene when it lands.
#pragma once

#include <string>

namespace g2p::bench {

struct RenderResults {
  double render_fps_128 = 0, render_fps_224 = 0;
  int threads = 0;
  int triangles = 0;
};

RenderResults RunRenderWorkloads(double min_seconds);
std::string ToJson(const RenderResults& r);
std::string ToTable(const RenderResults& r);

}  // namespace g2p::bench
