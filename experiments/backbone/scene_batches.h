// The learned backbone's training images: random scenes of the asset library
// (sim_bullet/scenes/) rendered at 128×128 with their dense labels (learners/backbone/), and a
// photometric augmentation of the training images (brightness, contrast, per-channel gain, pixel
// noise) so colour statistics alone do not decide a class.
#pragma once

#include <cstdint>
#include <string>

#include "learners/backbone/backbone_training.h"

namespace g2p::backbone {

// Scene i of stream s is SampleRandomScene(2·seed + s, i): every (seed, stream, i) is one scene,
// the same on any thread. Thread-safe (each call renders with a rasteriser of its own).
BatchSource SceneBatches(uint64_t seed);
int SceneClassCount();        // semantic classes of the renders
int FirstObjectSceneClass();  // class ids from here on are objects

// Writes scenes 0…n−1 of the training stream as PNGs (image | class mask, classes in distinct
// colours) into dir, to see what the backbone learns from. Returns the files written.
int WriteScenePictures(uint64_t seed, int n, const std::string& dir);

}  // namespace g2p::backbone
