// Randomised scenes drawn from the whole asset library, for training the learned backbone: a
// room of random fixtures (floor, walls, tables or counters, furniture boxes, flat appliances),
// a random set of the catalogue's objects on their surfaces, random sizes, colours, lights and
// cameras. It never uses a task replica's scene sampler, cameras or demos, so the robot's domain
// stays unseen by the backbone (as a web-trained backbone never saw the benchmark). The render's
// mask holds a semantic class per pixel (SceneClass), the renderer's depth is kept: free labels.
#pragma once

#include <cstdint>
#include <deque>
#include <string>
#include <vector>

#include "sim_bullet/render/renderer.h"

namespace g2p::scenes {

// Pixel classes of a random scene's mask. Objects: kFirstObject + their catalogue index.
enum SceneClass : int32_t {
  kSky = 0,  // nothing hit (the background colour)
  kFloor = 1,
  kWall = 2,
  kSurface = 3,    // tables and counters: what objects stand on
  kFurniture = 4,  // cabinets, shelves, racks, boxes on or beside the surfaces
  kAppliance = 5,  // flat fixtures on a surface: stoves, sinks, boards
  kFirstObject = 6,
};
int NumSceneClasses();                            // kFirstObject + the catalogue's kinds
std::string SceneClassName(int32_t scene_class);  // "sky", …, "bowl"

struct RandomScene {
  std::deque<render::Mesh> meshes;          // owned here: instances point into it (a deque keeps them put)
  std::vector<render::Instance> instances;  // id = SceneClass
  render::Camera camera;
  render::Lighting light;
  Eigen::Vector3f background = Eigen::Vector3f::Zero();
};

// The scene `index` of the stream `seed`: the same pair gives the same scene, on any thread.
RandomScene SampleRandomScene(uint64_t seed, uint64_t index, int image_size = 128);

// Renders it; frame.mask holds SceneClass values (kSky where nothing was hit), frame.depth metres.
void RenderRandomScene(const RandomScene& scene, render::Rasterizer& raster, render::Frame& frame);

}  // namespace g2p::scenes
