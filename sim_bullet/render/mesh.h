// Triangle meshes in an object's own frame, and the primitives kitchen and task scenes are
// built from: boxes, cylinders, spheres and lathed (revolved) profiles for bowls, cups, pots,
// bottles. Triangles wind counter-clockwise seen from outside, so normals point outward.
#pragma once

#include <Eigen/Core>
#include <utility>
#include <vector>

namespace g2p::render {

struct Mesh {
  std::vector<Eigen::Vector3f> vertices;
  std::vector<Eigen::Vector3i> triangles;  // indices into vertices

  void Append(const Mesh& other);  // merges other (same frame) into this
  float SignedVolume() const;      // > 0 for a closed mesh with outward normals
  bool IsClosed() const;           // every edge shared by exactly two triangles
};

Mesh Box(const Eigen::Vector3f& half_extents);                      // centred at the origin
Mesh Cylinder(float radius, float half_height, int segments = 24);  // axis z, centred
Mesh Sphere(float radius, int rings = 12, int segments = 24);
// Revolves a profile of (radius, z) points about z, from the bottom up. A first or last
// point with radius 0 closes that end with a fan; otherwise the end stays open. A concave
// vessel (bowl, cup) is a profile that goes up the outside and back down the inside.
Mesh Lathe(const std::vector<std::pair<float, float>>& profile, int segments = 24);

}  // namespace g2p::render
