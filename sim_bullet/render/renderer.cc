// The z-buffer rasteriser: transform, near-plane clip, project, scan with edge functions.
#include "sim_bullet/render/renderer.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "core/util/check.h"

namespace g2p::render {

Camera MakeCamera(int width, int height, float vertical_fov_deg, const Eigen::Isometry3f& T_wc) {
  Camera c;
  c.width = width;
  c.height = height;
  const float f = 0.5f * height / std::tan(0.5f * vertical_fov_deg * std::numbers::pi_v<float> / 180.0f);
  c.K << f, 0, 0.5f * width, 0, f, 0.5f * height, 0, 0, 1;
  c.T_wc = T_wc;
  return c;
}

Eigen::Isometry3f LookAt(const Eigen::Vector3f& eye, const Eigen::Vector3f& target, const Eigen::Vector3f& up) {
  const Eigen::Vector3f z = (target - eye).normalized();  // forward
  Eigen::Vector3f x = z.cross(up);                        // right (image x)
  if (x.norm() < 1e-6f) x = z.cross(Eigen::Vector3f::UnitX());
  x.normalize();
  const Eigen::Vector3f y = z.cross(x);  // down (image y)
  Eigen::Matrix3f R_cw;                  // columns: camera axes in world
  R_cw << x, y, z;
  Eigen::Isometry3f T_cw = Eigen::Isometry3f::Identity();
  T_cw.linear() = R_cw;
  T_cw.translation() = eye;
  return T_cw.inverse();
}

void Frame::Resize(int w, int h) {
  width = w;
  height = h;
  rgb.assign(static_cast<size_t>(w) * h * 3, 0);
  depth.assign(static_cast<size_t>(w) * h, 0.0f);
  mask.assign(static_cast<size_t>(w) * h, kBackgroundId);
}

namespace {

// Clips a camera-space triangle against z = near (Sutherland–Hodgman); 0, 3 or 4 vertices out.
int ClipNear(const Eigen::Vector3f (&in)[3], float near, Eigen::Vector3f (&out)[4]) {
  int n = 0;
  for (int i = 0; i < 3; ++i) {
    const Eigen::Vector3f& a = in[i];
    const Eigen::Vector3f& b = in[(i + 1) % 3];
    const bool ina = a.z() >= near, inb = b.z() >= near;
    if (ina) out[n++] = a;
    if (ina != inb) out[n++] = a + (b - a) * ((near - a.z()) / (b.z() - a.z()));
  }
  return n;
}

}  // namespace

void Rasterizer::DrawTriangle(const Eigen::Vector3f (&cam)[3], const Camera& c, uint8_t r, uint8_t g, uint8_t b,
                              int32_t id, Frame& f) {
  // Vertices snap to 1/256 pixel and edge functions are exact int64 arithmetic, so a pixel on
  // an edge shared by two triangles belongs to exactly one of them: no cracks, no double hits
  // (float edge functions left holes along diagonals once the compiler fused multiply-adds).
  constexpr int64_t kSub = 256;
  constexpr float kLimit = 1 << 20;  // |coordinate| in pixels; clipped triangles stay far below
  int64_t X[3], Y[3];
  float iz[3];
  for (int i = 0; i < 3; ++i) {
    iz[i] = 1.0f / cam[i].z();  // 1/z is linear in screen space: depth interpolates through it
    const float sx = std::clamp(c.K(0, 0) * cam[i].x() * iz[i] + c.K(0, 2), -kLimit, kLimit);
    const float sy = std::clamp(c.K(1, 1) * cam[i].y() * iz[i] + c.K(1, 2), -kLimit, kLimit);
    X[i] = std::llround(sx * kSub);
    Y[i] = std::llround(sy * kSub);
  }
  // With y down, a triangle wound counter-clockwise seen from outside has negative area here:
  // anything else faces away (or is degenerate) and is culled.
  const int64_t area = (X[1] - X[0]) * (Y[2] - Y[0]) - (Y[1] - Y[0]) * (X[2] - X[0]);
  if (area >= 0) return;
  // Flip to positive orientation: edge i runs from vertex (i+1) to (i+2) of the order 0, 2, 1.
  const int order[3] = {0, 2, 1};
  int64_t ex[3], ey[3], e0[3];  // edge i: E_i(p) = ex·(py − y_a) − ey·(px − x_a)
  bool tie[3];
  const int64_t px0 = std::max<int64_t>(0, std::min({X[0], X[1], X[2]}) / kSub);
  const int64_t px1 = std::min<int64_t>(f.width - 1, std::max({X[0], X[1], X[2]}) / kSub + 1);
  const int64_t py0 = std::max<int64_t>(0, std::min({Y[0], Y[1], Y[2]}) / kSub);
  const int64_t py1 = std::min<int64_t>(f.height - 1, std::max({Y[0], Y[1], Y[2]}) / kSub + 1);
  if (px0 > px1 || py0 > py1) return;
  const int64_t cx = px0 * kSub + kSub / 2, cy = py0 * kSub + kSub / 2;  // first pixel centre
  int vert[3];  // the vertex opposite each edge, for the barycentric weights
  for (int i = 0; i < 3; ++i) {
    const int a = order[(i + 1) % 3], bb = order[(i + 2) % 3];
    vert[i] = order[i];
    ex[i] = X[bb] - X[a];
    ey[i] = Y[bb] - Y[a];
    e0[i] = ex[i] * (cy - Y[a]) - ey[i] * (cx - X[a]);
    tie[i] = ey[i] > 0 || (ey[i] == 0 && ex[i] < 0);  // exactly one of a→b, b→a owns the edge
  }
  const double inv_area = -1.0 / static_cast<double>(area);
  for (int64_t y = py0; y <= py1; ++y) {
    int64_t e[3];
    for (int i = 0; i < 3; ++i) e[i] = e0[i] + ex[i] * (y - py0) * kSub;
    for (int64_t x = px0; x <= px1; ++x) {
      bool inside = true;
      for (int i = 0; i < 3; ++i) inside = inside && (e[i] > 0 || (e[i] == 0 && tie[i]));
      if (inside) {
        double w[3];
        for (int i = 0; i < 3; ++i) w[vert[i]] = static_cast<double>(e[i]) * inv_area;
        const float z = static_cast<float>(1.0 / (w[0] * iz[0] + w[1] * iz[1] + w[2] * iz[2]));
        const size_t p = static_cast<size_t>(y) * f.width + x;
        if (f.mask[p] == kBackgroundId || z < f.depth[p]) {
          f.depth[p] = z;
          f.mask[p] = id;
          f.rgb[3 * p] = r;
          f.rgb[3 * p + 1] = g;
          f.rgb[3 * p + 2] = b;
        }
      }
      for (int i = 0; i < 3; ++i) e[i] -= ey[i] * kSub;
    }
  }
}

void Rasterizer::Render(const std::vector<Instance>& scene, const Camera& c, const Lighting& light, Frame& f,
                        const Eigen::Vector3f& background) {
  G2P_CHECK(c.width > 0 && c.height > 0 && c.near > 0, c.width, c.height, c.near);
  f.Resize(c.width, c.height);
  for (size_t p = 0; p < f.mask.size(); ++p)
    for (int ch = 0; ch < 3; ++ch)
      f.rgb[3 * p + ch] = static_cast<uint8_t>(std::clamp(background[ch], 0.0f, 1.0f) * 255.0f + 0.5f);
  const Eigen::Vector3f to_light = light.direction.normalized();
  for (const Instance& inst : scene) {
    G2P_CHECK(inst.mesh != nullptr && inst.id >= 0, inst.id);
    const Eigen::Isometry3f T = c.T_wc * inst.pose;  // object → camera
    cam_.resize(inst.mesh->vertices.size());
    for (size_t i = 0; i < cam_.size(); ++i) cam_[i] = T * inst.mesh->vertices[i];
    const Eigen::Matrix3f R_wo = inst.pose.linear();
    for (const auto& t : inst.mesh->triangles) {
      const Eigen::Vector3f tri[3] = {cam_[t[0]], cam_[t[1]], cam_[t[2]]};
      if (tri[0].z() < c.near && tri[1].z() < c.near && tri[2].z() < c.near) continue;
      // Flat Lambert shading from the world-space face normal.
      const Eigen::Vector3f& v0 = inst.mesh->vertices[t[0]];
      const Eigen::Vector3f n =
          (R_wo * (inst.mesh->vertices[t[1]] - v0).cross(inst.mesh->vertices[t[2]] - v0)).normalized();
      const float lambert = std::max(0.0f, n.dot(to_light));
      uint8_t rgb[3];
      for (int ch = 0; ch < 3; ++ch) {
        const float v = inst.colour[ch] * (light.ambient + light.intensity * light.colour[ch] * lambert);
        rgb[ch] = static_cast<uint8_t>(std::clamp(v, 0.0f, 1.0f) * 255.0f + 0.5f);
      }
      Eigen::Vector3f clipped[4];
      const int k = ClipNear(tri, c.near, clipped);
      for (int i = 1; i + 1 < k; ++i) {  // fan of the clipped polygon
        const Eigen::Vector3f part[3] = {clipped[0], clipped[i], clipped[i + 1]};
        DrawTriangle(part, c, rgb[0], rgb[1], rgb[2], inst.id, f);
      }
    }
  }
}

void ReplaceBackground(Frame& frame, const std::vector<uint8_t>& image) {
  G2P_CHECK(image.size() == frame.rgb.size(), image.size(), frame.rgb.size());
  for (size_t p = 0; p < frame.mask.size(); ++p)
    if (frame.mask[p] == kBackgroundId)
      for (int ch = 0; ch < 3; ++ch) frame.rgb[3 * p + ch] = image[3 * p + ch];
}

std::vector<float> MaskCentroids(const Frame& f, int32_t ids) {
  std::vector<double> sum(3 * static_cast<size_t>(std::max(ids, 0)), 0.0);
  for (int y = 0; y < f.height; ++y)
    for (int x = 0; x < f.width; ++x) {
      const int32_t id = f.mask[static_cast<size_t>(y) * f.width + x];
      if (id < 0 || id >= ids) continue;
      sum[3 * id] += x + 0.5, sum[3 * id + 1] += y + 0.5, sum[3 * id + 2] += 1;
    }
  std::vector<float> out(sum.size(), 0.0f);
  for (size_t i = 0; i < out.size(); i += 3) {
    const double n = sum[i + 2];
    if (n == 0) continue;
    out[i] = static_cast<float>(sum[i] / n / f.width);
    out[i + 1] = static_cast<float>(sum[i + 1] / n / f.height);
    out[i + 2] = static_cast<float>(n);
  }
  return out;
}

}  // namespace g2p::render
