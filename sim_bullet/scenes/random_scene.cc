// Random scenes for the learned backbone (random_scene.h).
#include "sim_bullet/scenes/random_scene.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "core/random/rng.h"
#include "core/util/check.h"
#include "sim_bullet/kitchen/objects.h"

namespace g2p::scenes {
namespace {

using Eigen::Vector3f;

// The fixture colours of the kitchen layouts (wood, stone, steel, wall, floor) and a few more;
// half the time a fixture takes a random colour instead, so colour alone never names a class.
const Vector3f kPalette[] = {{0.55f, 0.38f, 0.22f}, {0.75f, 0.74f, 0.7f},  {0.6f, 0.62f, 0.65f},
                             {0.86f, 0.84f, 0.78f}, {0.45f, 0.4f, 0.35f},  {0.6f, 0.45f, 0.3f},
                             {0.15f, 0.15f, 0.15f}, {0.35f, 0.22f, 0.12f}, {0.9f, 0.9f, 0.88f}};

Vector3f Jitter(const Vector3f& c, Rng& rng, float amount) {
  Vector3f out;
  for (int i = 0; i < 3; ++i) out[i] = std::clamp(c[i] + static_cast<float>(rng.Uniform(-amount, amount)), 0.02f, 1.0f);
  return out;
}

Vector3f FixtureColour(Rng& rng) {
  if (rng.Bernoulli(0.5)) return Jitter(kPalette[rng.Integer(0, std::size(kPalette))], rng, 0.08f);
  return Vector3f(rng.Uniform(0.05, 0.95), rng.Uniform(0.05, 0.95), rng.Uniform(0.05, 0.95));
}

float U(Rng& rng, double lo, double hi) {
  return static_cast<float>(rng.Uniform(lo, hi));
}

void AddBox(RandomScene& s, const Vector3f& centre, const Vector3f& half, float yaw, const Vector3f& colour,
            int32_t scene_class) {
  s.meshes.push_back(render::Box(half));
  render::Instance inst;
  inst.mesh = &s.meshes.back();
  inst.pose = Eigen::Translation3f(centre) * Eigen::AngleAxisf(yaw, Vector3f::UnitZ());
  inst.colour = colour;
  inst.id = scene_class;
  s.instances.push_back(inst);
}

// A surface objects stand on: its top centre, half extents in its own frame, yaw.
struct Surface {
  Vector3f top;
  float half_x, half_y, yaw;
  Vector3f At(float u, float v) const {  // u, v in [−1, 1] over the top
    const Vector3f local(u * half_x, v * half_y, 0.0f);
    return top + Eigen::AngleAxisf(yaw, Vector3f::UnitZ()) * local;
  }
};

void AddRoom(RandomScene& s, Rng& rng) {
  AddBox(s, Vector3f(0, 0, -0.02f), Vector3f(4, 4, 0.02f), 0, FixtureColour(rng), kFloor);
  const int walls = static_cast<int>(rng.Integer(0, 4));
  for (int w = 0; w < walls; ++w) {  // at a random distance on each of four sides
    const float d = U(rng, 1.0, 2.5), angle = static_cast<float>(w * std::numbers::pi / 2);
    const Vector3f c(d * std::cos(angle), d * std::sin(angle), 1.3f);
    AddBox(s, c, Vector3f(0.02f, 3.0f, 1.3f), angle, FixtureColour(rng), kWall);
  }
}

// The work surface (a table or counter) at the origin, plus furniture and appliances on it.
Surface AddWorkSurface(RandomScene& s, Rng& rng) {
  const float hx = U(rng, 0.25, 0.7), hy = U(rng, 0.3, 0.9), height = U(rng, 0.7, 1.0), yaw = U(rng, -0.4, 0.4);
  AddBox(s, Vector3f(0, 0, height / 2), Vector3f(hx, hy, height / 2), yaw, FixtureColour(rng), kSurface);
  Surface top{Vector3f(0, 0, height), hx, hy, yaw};
  const int furniture = static_cast<int>(rng.Integer(0, 3));
  for (int i = 0; i < furniture; ++i) {  // cabinets and racks standing on the surface's edge
    const Vector3f half(U(rng, 0.04, 0.16), U(rng, 0.05, 0.2), U(rng, 0.05, 0.2));
    Vector3f c = top.At(U(rng, -0.9, 0.9), rng.Bernoulli(0.5) ? -0.8f : 0.8f);
    c.z() += half.z();
    AddBox(s, c, half, yaw + U(rng, -0.2, 0.2), FixtureColour(rng), kFurniture);
  }
  const int appliances = static_cast<int>(rng.Integer(0, 3));
  for (int i = 0; i < appliances; ++i) {  // stoves, sinks, boards: flat plates on the top
    const Vector3f half(U(rng, 0.08, 0.27), U(rng, 0.08, 0.3), U(rng, 0.002, 0.01));
    Vector3f c = top.At(U(rng, -0.6, 0.6), U(rng, -0.6, 0.6));
    c.z() += half.z();
    AddBox(s, c, half, yaw + U(rng, -0.1, 0.1), FixtureColour(rng), kAppliance);
  }
  if (rng.Bernoulli(0.4)) {  // a shelf or a second counter beside the surface
    const float side = rng.Bernoulli(0.5) ? 1.0f : -1.0f, h = U(rng, 0.5, 1.4);
    const Vector3f half(U(rng, 0.12, 0.3), U(rng, 0.3, 0.8), rng.Bernoulli(0.5) ? 0.015f : h / 2);
    const Vector3f c = Eigen::AngleAxisf(yaw, Vector3f::UnitZ()) *
                       Vector3f(side * (hx + half.x() + U(rng, 0.1, 0.6)), 0, half.z() > 0.1f ? h / 2 : h);
    AddBox(s, c, half, yaw, FixtureColour(rng), half.z() > 0.1f ? kSurface : kFurniture);
  }
  return top;
}

// Objects of random kinds on the surface: a kind's own colour jittered, or another colour.
void AddObjects(RandomScene& s, const Surface& top, Rng& rng) {
  const auto& catalog = kitchen::Catalog();
  const int n = static_cast<int>(rng.Integer(2, 9));
  for (int i = 0; i < n; ++i) {
    const int k = static_cast<int>(rng.Integer(0, static_cast<int64_t>(catalog.size())));
    const kitchen::ObjectKind& kind = catalog[static_cast<size_t>(k)];
    const float scale = U(rng, 0.8, 1.25);
    render::Mesh mesh = kind.mesh;
    for (auto& v : mesh.vertices) v *= scale;
    s.meshes.push_back(std::move(mesh));
    render::Instance inst;
    inst.mesh = &s.meshes.back();
    Eigen::Isometry3f pose = Eigen::Translation3f(top.At(U(rng, -0.85, 0.85), U(rng, -0.85, 0.85))) *
                             Eigen::AngleAxisf(U(rng, -3.14159, 3.14159), Vector3f::UnitZ());
    if (rng.Bernoulli(0.12)) pose.translation().z() += U(rng, 0.05, 0.3);  // held up, as a hand lifts it
    inst.pose = pose;
    inst.colour = rng.Bernoulli(0.7) ? Jitter(kind.colour, rng, 0.12f) : FixtureColour(rng);
    inst.id = kFirstObject + k;
    s.instances.push_back(inst);
  }
}

// A camera looking at a point of the surface from a random side, distance, height and field of view.
render::Camera RandomCamera(const Surface& top, int size, Rng& rng) {
  const Vector3f target = top.At(U(rng, -0.6, 0.6), U(rng, -0.6, 0.6)) + Vector3f(0, 0, U(rng, 0.0, 0.1));
  const float distance = U(rng, 0.45, 1.8), azimuth = U(rng, -3.14159, 3.14159),
              elevation = U(rng, 0.25, 1.35);  // radians above the horizontal
  const Vector3f eye = target + distance * Vector3f(std::cos(elevation) * std::cos(azimuth),
                                                    std::cos(elevation) * std::sin(azimuth), std::sin(elevation));
  return render::MakeCamera(size, size, U(rng, 40, 75), render::LookAt(eye, target));
}

render::Lighting RandomLight(Rng& rng) {
  render::Lighting l;
  l.direction = Vector3f(U(rng, -1, 1), U(rng, -1, 1), U(rng, 0.2, 1.2)).normalized();
  l.colour = Jitter(Vector3f::Ones(), rng, 0.15f);
  l.intensity = U(rng, 0.45, 1.05);
  l.ambient = U(rng, 0.2, 0.5);
  return l;
}

}  // namespace

int NumSceneClasses() {
  return kFirstObject + static_cast<int>(kitchen::Catalog().size());
}

std::string SceneClassName(int32_t c) {
  static const char* fixed[] = {"sky", "floor", "wall", "surface", "furniture", "appliance"};
  G2P_CHECK(c >= 0 && c < NumSceneClasses(), c);
  return c < kFirstObject ? fixed[c] : kitchen::Catalog()[static_cast<size_t>(c - kFirstObject)].name;
}

RandomScene SampleRandomScene(uint64_t seed, uint64_t index, int image_size) {
  Rng rng(seed, index);
  RandomScene s;
  AddRoom(s, rng);
  const Surface top = AddWorkSurface(s, rng);
  AddObjects(s, top, rng);
  s.camera = RandomCamera(top, image_size, rng);
  s.light = RandomLight(rng);
  s.background = Vector3f(U(rng, 0, 1), U(rng, 0, 1), U(rng, 0, 1));
  return s;
}

void RenderRandomScene(const RandomScene& scene, render::Rasterizer& raster, render::Frame& frame) {
  raster.Render(scene.instances, scene.camera, scene.light, frame, scene.background);
  for (int32_t& m : frame.mask)
    if (m == render::kBackgroundId) m = kSky;
}

}  // namespace g2p::scenes
