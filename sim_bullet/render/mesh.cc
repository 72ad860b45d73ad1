// Mesh primitives and mesh checks.
#include "sim_bullet/render/mesh.h"

#include <Eigen/Geometry>
#include <cmath>
#include <map>
#include <numbers>

#include "core/util/check.h"

namespace g2p::render {

void Mesh::Append(const Mesh& other) {
  const int base = static_cast<int>(vertices.size());
  vertices.insert(vertices.end(), other.vertices.begin(), other.vertices.end());
  for (const auto& t : other.triangles) triangles.push_back(t + Eigen::Vector3i::Constant(base));
}

float Mesh::SignedVolume() const {
  double v = 0;  // Σ over triangles of the tetrahedron to the origin, a·(b×c)/6
  for (const auto& t : triangles)
    v += vertices[t[0]].cast<double>().dot(vertices[t[1]].cast<double>().cross(vertices[t[2]].cast<double>())) / 6.0;
  return static_cast<float>(v);
}

bool Mesh::IsClosed() const {
  std::map<std::pair<int, int>, int> directed;  // a closed, consistently wound mesh has each
  for (const auto& t : triangles)               // directed edge once and its reverse once
    for (int e = 0; e < 3; ++e) ++directed[{t[e], t[(e + 1) % 3]}];
  for (const auto& [edge, count] : directed) {
    if (count != 1) return false;
    const auto rev = directed.find({edge.second, edge.first});
    if (rev == directed.end() || rev->second != 1) return false;
  }
  return !triangles.empty();
}

Mesh Box(const Eigen::Vector3f& h) {
  Mesh m;
  for (int i = 0; i < 8; ++i)
    m.vertices.emplace_back((i & 1) ? h.x() : -h.x(), (i & 2) ? h.y() : -h.y(), (i & 4) ? h.z() : -h.z());
  // Two triangles per face, counter-clockwise from outside.
  const int quads[6][4] = {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4}, {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}};
  for (const auto& q : quads) {
    m.triangles.emplace_back(q[0], q[1], q[2]);
    m.triangles.emplace_back(q[0], q[2], q[3]);
  }
  return m;
}

Mesh Lathe(const std::vector<std::pair<float, float>>& profile, int segments) {
  G2P_CHECK(profile.size() >= 2 && segments >= 3, profile.size(), segments);
  Mesh m;
  const int n = static_cast<int>(profile.size());
  // Ring k of point i at vertex i·segments + k; a zero-radius point still gets a ring (degenerate
  // triangles there are dropped) so the indexing stays uniform.
  for (const auto& [r, z] : profile)
    for (int k = 0; k < segments; ++k) {
      const double a = 2.0 * std::numbers::pi * k / segments;
      m.vertices.emplace_back(static_cast<float>(r * std::cos(a)), static_cast<float>(r * std::sin(a)), z);
    }
  auto at = [&](int i, int k) {
    return i * segments + (k % segments);
  };
  for (int i = 0; i + 1 < n; ++i)
    for (int k = 0; k < segments; ++k) {
      // Going up the profile with the angle increasing counter-clockwise: outward-facing winding.
      const int a = at(i, k), b = at(i, k + 1), c = at(i + 1, k + 1), d = at(i + 1, k);
      if (profile[i].first > 0) m.triangles.emplace_back(a, b, c);
      if (profile[i + 1].first > 0) m.triangles.emplace_back(a, c, d);
    }
  // Weld each zero-radius ring to one vertex so caps are closed (IsClosed counts real edges).
  for (int i = 0; i < n; ++i)
    if (profile[i].first == 0)
      for (auto& t : m.triangles)
        for (int e = 0; e < 3; ++e)
          if (t[e] / segments == i) t[e] = i * segments;
  return m;
}

Mesh Cylinder(float radius, float half_height, int segments) {
  return Lathe({{0.0f, -half_height}, {radius, -half_height}, {radius, half_height}, {0.0f, half_height}}, segments);
}

Mesh Sphere(float radius, int rings, int segments) {
  G2P_CHECK(rings >= 2, rings);
  std::vector<std::pair<float, float>> profile;
  for (int i = 0; i <= rings; ++i) {
    const double polar = std::numbers::pi * (1.0 - static_cast<double>(i) / rings);  // from the bottom pole
    const float r = i == 0 || i == rings ? 0.0f : static_cast<float>(radius * std::sin(polar));
    profile.emplace_back(r, static_cast<float>(radius * std::cos(polar)));
  }
  return Lathe(profile, segments);
}

}  // namespace g2p::render
