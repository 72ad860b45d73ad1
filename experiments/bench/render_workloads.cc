// The render benchmark (see render_workloads.h).
#include "experiments/bench/render_workloads.h"

#include <cmath>
#include <nlohmann/json.hpp>
#include <sstream>

#include "core/parallel/parallel.h"
#include "experiments/bench/measure.h"
#include "sim_bullet/render/renderer.h"

namespace g2p::bench {
namespace {

using Eigen::Vector3f;
using render::Instance;
using render::Mesh;

struct Scene {
  std::vector<Mesh> meshes;
  std::vector<Instance> instances;
  void Add(Mesh m, const Vector3f& at, const Vector3f& colour) {
    meshes.push_back(std::move(m));
    placements.push_back({at, colour});
  }
  void Finish() {  // pointers into meshes are taken once the vector stops growing
    for (size_t i = 0; i < meshes.size(); ++i) {
      Instance inst;
      inst.mesh = &meshes[i];
      inst.pose = Eigen::Isometry3f(Eigen::Translation3f(placements[i].first));
      inst.colour = placements[i].second;
      inst.id = static_cast<int32_t>(i);
      instances.push_back(inst);
    }
  }
  std::vector<std::pair<Vector3f, Vector3f>> placements;
};

Scene StandInKitchen() {
  Scene s;
  const Vector3f wall(0.85f, 0.83f, 0.78f), wood(0.55f, 0.38f, 0.22f), steel(0.6f, 0.62f, 0.65f);
  s.Add(render::Box({3, 3, 0.01f}), {0, 0, -0.01f}, {0.5f, 0.45f, 0.4f});
  s.Add(render::Box({0.01f, 3, 1.4f}), {2.0f, 0, 1.4f}, wall);
  s.Add(render::Box({3, 0.01f, 1.4f}), {0, 1.8f, 1.4f}, wall);
  s.Add(render::Box({3, 0.01f, 1.4f}), {0, -1.8f, 1.4f}, wall);
  s.Add(render::Box({0.3f, 1.5f, 0.45f}), {1.6f, 0, 0.45f}, wood);        // counter
  s.Add(render::Box({0.28f, 0.3f, 0.02f}), {1.6f, -0.8f, 0.92f}, steel);  // stove top
  s.Add(render::Box({0.25f, 0.3f, 0.08f}), {1.6f, 0.8f, 0.86f}, steel);   // sink
  s.Add(render::Box({0.15f, 0.6f, 0.01f}), {1.85f, 0, 1.5f}, wood);       // shelf
  s.Add(render::Box({0.2f, 0.25f, 0.3f}), {1.7f, 0.3f, 1.2f}, wood);      // cabinet
  const std::vector<std::pair<float, float>> bowl = {{0, 0},          {0.05f, 0},       {0.08f, 0.05f},
                                                     {0.075f, 0.05f}, {0.045f, 0.006f}, {0, 0.006f}};
  const std::vector<std::pair<float, float>> bottle = {{0, 0},          {0.04f, 0},     {0.04f, 0.2f},
                                                       {0.015f, 0.26f}, {0.015f, 0.3f}, {0, 0.3f}};
  const std::vector<std::pair<float, float>> pot = {{0, 0},         {0.12f, 0},     {0.12f, 0.14f},
                                                    {0.11f, 0.14f}, {0.11f, 0.01f}, {0, 0.01f}};
  for (int i = 0; i < 4; ++i)
    s.Add(render::Lathe(bowl, 48), {1.5f, -0.5f + 0.3f * i, 0.9f}, {0.9f, 0.3f + 0.15f * i, 0.2f});
  for (int i = 0; i < 3; ++i) s.Add(render::Lathe(bottle, 32), {1.7f, 0.6f + 0.1f * i, 0.9f}, {0.1f, 0.4f, 0.15f});
  s.Add(render::Lathe(pot, 48), {1.6f, -0.8f, 0.94f}, steel);
  for (int i = 0; i < 3; ++i) s.Add(render::Box({0.05f, 0.04f, 0.02f}), {1.45f, 0.2f * i, 0.92f}, {0.95f, 0.95f, 0.8f});
  s.Add(render::Sphere(0.04f, 12, 24), {1.4f, -0.2f, 0.94f}, {0.8f, 0.1f, 0.1f});
  s.Finish();
  return s;
}

double FramesPerSecond(const Scene& scene, int size, const MeasureOptions& m) {
  constexpr int kFramesPerStep = 64;
  return ItemsPerSecond(
      [&] {
        ParallelFor(kFramesPerStep, 4, [&](int64_t lo, int64_t hi) {
          render::Rasterizer r;
          render::Frame f;
          for (int64_t i = lo; i < hi; ++i) {
            const float yaw = -0.6f + 1.2f * static_cast<float>(i) / kFramesPerStep;  // a head sweep
            const Vector3f eye(0.6f, 0.0f, 1.6f);
            const Vector3f target = eye + Vector3f(std::cos(yaw), std::sin(yaw), -0.6f);
            r.Render(scene.instances, render::MakeCamera(size, size, 70.0f, render::LookAt(eye, target)),
                     render::Lighting{}, f);
          }
        });
      },
      kFramesPerStep, m);
}

}  // namespace

RenderResults RunRenderWorkloads(double min_seconds) {
  const Scene scene = StandInKitchen();
  RenderResults r;
  r.threads = MaxThreads();
  for (const auto& mesh : scene.meshes) r.triangles += static_cast<int>(mesh.triangles.size());
  const MeasureOptions m{.min_seconds = min_seconds};
  r.render_fps_128 = FramesPerSecond(scene, 128, m);
  r.render_fps_224 = FramesPerSecond(scene, 224, m);
  return r;
}

std::string ToJson(const RenderResults& r) {
  return nlohmann::json{
      {"render_fps_128", r.render_fps_128}, {"render_fps_224", r.render_fps_224}, {"threads", r.threads}}
      .dump();
}

std::string ToTable(const RenderResults& r) {
  std::ostringstream os;
  os.precision(1);
  os << std::fixed << "g2p bench render (" << r.threads << " threads, " << r.triangles << " triangles)\n"
     << "  render_fps_128  " << r.render_fps_128 << "  frames/s\n"
     << "  render_fps_224  " << r.render_fps_224 << "  frames/s\n";
  return os.str();
}

}  // namespace g2p::bench
