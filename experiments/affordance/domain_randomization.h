// Domain randomisation of rendered frames for pre-training (Sec. III-C): a random light
// (direction, colour, intensity, ambient) through the renderer's hook; a random procedural
// texture where the mask shows background, walls or floor; then a colour and blur jitter
// (OpenCV). One draw per variant, seeded, so a cache is reproducible.
#pragma once

#include <cstdint>
#include <vector>

#include "core/random/rng.h"
#include "sim_bullet/render/renderer.h"

namespace g2p::affordance {

render::Lighting RandomLighting(Rng& rng);
// Replaces background pixels, and those of the mask ids listed (walls, floor), by a random texture.
void RandomBackground(render::Frame& frame, const std::vector<int32_t>& ids, Rng& rng);
void ColourJitter(render::Frame& frame, Rng& rng);

}  // namespace g2p::affordance
