// A compact z-buffer rasteriser: RGB, depth and object-id mask of a world state seen by a
// pinhole camera, with flat Lambert shading and the hooks domain randomisation needs
// (lighting direction, colour and intensity; background replacement by mask). It runs on the
// CPU with no display; one Rasterizer per thread renders one frame at a time.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>
#include <vector>

#include "sim_bullet/render/mesh.h"

namespace g2p::render {

// Camera frame: x right, y down, z forward (docs/formats.md's T_wc convention).
struct Camera {
  Eigen::Matrix3f K = Eigen::Matrix3f::Identity();
  Eigen::Isometry3f T_wc = Eigen::Isometry3f::Identity();  // world → camera
  int width = 128, height = 128;
  float near = 0.02f;  // triangles are clipped here
};

// A pinhole camera with square pixels, principal point at the image centre.
Camera MakeCamera(int width, int height, float vertical_fov_deg, const Eigen::Isometry3f& T_wc);
// world → camera pose looking from eye at target, with world "up" mapped to image up.
Eigen::Isometry3f LookAt(const Eigen::Vector3f& eye, const Eigen::Vector3f& target,
                         const Eigen::Vector3f& up = Eigen::Vector3f::UnitZ());

struct Lighting {
  Eigen::Vector3f direction = Eigen::Vector3f(0.3f, -0.4f, 1.0f).normalized();  // towards the light, world
  Eigen::Vector3f colour = Eigen::Vector3f::Ones();
  float intensity = 0.8f;
  float ambient = 0.35f;
};

struct Instance {
  const Mesh* mesh = nullptr;
  Eigen::Isometry3f pose = Eigen::Isometry3f::Identity();      // object → world
  Eigen::Vector3f colour = Eigen::Vector3f(0.7f, 0.7f, 0.7f);  // albedo in [0, 1]
  int32_t id = 0;                                              // written to the mask; use ≥ 0
};

inline constexpr int32_t kBackgroundId = -1;

struct Frame {
  int width = 0, height = 0;
  std::vector<uint8_t> rgb;   // [H, W, 3], row-major
  std::vector<float> depth;   // [H, W] camera z in metres; 0 where nothing was hit
  std::vector<int32_t> mask;  // [H, W] Instance::id, kBackgroundId where nothing was hit

  void Resize(int w, int h);
};

class Rasterizer {
 public:
  // Renders scene into frame (resized to the camera), background colour where nothing is hit.
  void Render(const std::vector<Instance>& scene, const Camera& camera, const Lighting& light, Frame& frame,
              const Eigen::Vector3f& background = Eigen::Vector3f(0.0f, 0.0f, 0.0f));

 private:
  void DrawTriangle(const Eigen::Vector3f (&cam)[3], const Camera& c, uint8_t r, uint8_t g, uint8_t b, int32_t id,
                    Frame& f);
  std::vector<Eigen::Vector3f> cam_;  // per-instance camera-frame vertices (reused)
};

// Domain randomisation: replaces every background pixel (mask == kBackgroundId) by the same
// pixel of `image` ([H, W, 3] of the frame's size).
void ReplaceBackground(Frame& frame, const std::vector<uint8_t>& image);

// For each mask id 0 … ids − 1: the mean of its pixels' centres as u, v ∈ [0, 1] of the image and
// its pixel count (0: not in view, u = v = 0). ids × 3 values; other ids are ignored.
std::vector<float> MaskCentroids(const Frame& frame, int32_t ids);

}  // namespace g2p::render
