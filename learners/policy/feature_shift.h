// Random-shift augmentation of backbone feature maps: the feature-map counterpart of Diffusion
// Policy's random image crop (and DrQ's pad-and-crop). Our backbone is frozen and its features are
// cached, so training never sees the images it could crop; shifting a [C, H, W] map by whole
// cells, edges replicated, is what cropping the image by the backbone's stride does to a
// convolutional backbone's features. It makes a policy trained on few scenes read what an object
// looks like rather than where exactly its pixels fell in each demo.
#pragma once

#include "core/random/rng.h"
#include "core/tensor/tensor.h"

namespace g2p::learners {

// Each of maps' N rows [N, C, H, W] shifted in place by its own (dy, dx), uniform in
// [−max_shift, max_shift]²: row n's cell (y, x) takes the old cell (y + dy, x + dx), clamped to
// the map. max_shift 0 leaves the maps untouched and draws nothing.
void RandomShift(Tensor& maps, int64_t max_shift, Rng& rng);

}  // namespace g2p::learners
