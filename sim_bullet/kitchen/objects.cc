// The object catalogue: meshes from primitives and lathed profiles, collision as convex parts.
#include "sim_bullet/kitchen/objects.h"

#include <cmath>
#include <numbers>

#include "core/util/check.h"
#include "core/util/find_named.h"

namespace g2p::kitchen {
namespace {

using Eigen::Vector3f;
using Profile = std::vector<std::pair<float, float>>;

CollisionPart BoxPart(const Vector3f& half, const Vector3f& centre, float yaw = 0.0f) {
  CollisionPart p;
  p.half_extents = half;
  p.pose = Eigen::Translation3f(centre) * Eigen::AngleAxisf(yaw, Vector3f::UnitZ());
  return p;
}

CollisionPart CylinderPart(float radius, float half_height, const Vector3f& centre) {
  CollisionPart p;
  p.type = CollisionPart::Type::kCylinder;
  p.half_extents = Vector3f(radius, radius, half_height);
  p.pose = Eigen::Isometry3f(Eigen::Translation3f(centre));
  return p;
}

// An open vessel: a disc base and a ring of wall boxes, so things can sit inside it (Bullet
// cannot collide with a concave mesh on a dynamic body; a compound of convex parts can).
std::vector<CollisionPart> VesselParts(float radius, float height, float wall, float base) {
  std::vector<CollisionPart> parts = {CylinderPart(radius, base / 2, {0, 0, base / 2})};
  constexpr int kWalls = 10;
  const float chord = 2.0f * radius * std::sin(std::numbers::pi_v<float> / kWalls);
  for (int k = 0; k < kWalls; ++k) {
    const float a = 2.0f * std::numbers::pi_v<float> * k / kWalls;
    // Walls stand on the base, not on the table: a resting vessel then touches its support
    // with one part instead of eleven (a large share of the physics cost, measured).
    const float h = 0.5f * (height - base);
    parts.push_back(BoxPart({wall / 2, chord / 2, h},
                            {(radius - wall / 2) * std::cos(a), (radius - wall / 2) * std::sin(a), base + h}, a));
  }
  return parts;
}

// A vessel's lathe profile: up the outside from the bottom centre, over the rim, down the inside.
Profile VesselProfile(float bottom_r, float top_r, float height, float wall) {
  return {{0, 0}, {bottom_r, 0}, {top_r, height}, {top_r - wall, height}, {bottom_r - wall, wall}, {0, wall}};
}

ObjectKind Vessel(std::string name, std::string zh, float bottom_r, float top_r, float height, float capacity_ml,
                  float mass, Vector3f colour) {
  ObjectKind k;
  k.name = std::move(name);
  k.name_zh = std::move(zh);
  k.category = Category::kVessel;
  const float wall = std::max(0.004f, 0.06f * top_r);
  k.mesh = render::Lathe(VesselProfile(bottom_r, top_r, height, wall), 32);
  k.parts = VesselParts(0.5f * (bottom_r + top_r), height, wall, wall);
  k.mass_kg = mass;
  k.capacity_ml = capacity_ml;
  k.rim_radius = top_r - wall;
  k.height = height;
  k.colour = colour;
  return k;
}

ObjectKind Solid(std::string name, std::string zh, Category c, render::Mesh mesh, std::vector<CollisionPart> parts,
                 float mass, float height, Vector3f colour) {
  ObjectKind k;
  k.name = std::move(name);
  k.name_zh = std::move(zh);
  k.category = c;
  k.mesh = std::move(mesh);
  k.parts = std::move(parts);
  k.mass_kg = mass;
  k.height = height;
  k.colour = colour;
  return k;
}

render::Mesh Shifted(render::Mesh m, const Vector3f& by) {
  for (auto& v : m.vertices) v += by;
  return m;
}

std::vector<CollisionPart> Shifted(std::vector<CollisionPart> parts, const Vector3f& by) {
  for (auto& p : parts) p.pose = Eigen::Translation3f(by) * p.pose;
  return parts;
}

ObjectKind Bottle(std::string name, std::string zh, float body_r, float shoulder, float neck, float neck_r,
                  float height, float mass, Vector3f colour) {
  render::Mesh mesh =
      render::Lathe({{0, 0}, {body_r, 0}, {body_r, shoulder}, {neck_r, neck}, {neck_r, height}, {0, height}}, 24);
  const float neck_half = 0.5f * (height - shoulder);
  return Solid(std::move(name), std::move(zh), Category::kVessel, std::move(mesh),
               {CylinderPart(body_r, shoulder / 2, {0, 0, shoulder / 2}),
                CylinderPart(neck_r, neck_half, {0, 0, shoulder + neck_half})},
               mass, height, colour);
}

// A box lying flat, its origin at the bottom centre.
ObjectKind Block(std::string name, std::string zh, const Vector3f& half, float mass, Vector3f colour) {
  return Solid(std::move(name), std::move(zh), Category::kItem, Shifted(render::Box(half), {0, 0, half.z()}),
               {BoxPart(half, {0, 0, half.z()})}, mass, 2 * half.z(), colour);
}

float PartsVolume(const ObjectKind& k) {
  float v = 0;
  for (const CollisionPart& p : k.parts) v += PartVolume(p);
  return v;
}

// `resized` given the catalogue kind's name, Chinese name, colour, category and density.
ObjectKind Like(const ObjectKind& catalogue, ObjectKind resized) {
  resized.name = catalogue.name;
  resized.name_zh = catalogue.name_zh;
  resized.category = catalogue.category;
  resized.colour = catalogue.colour;
  resized.graspable = catalogue.graspable;
  resized.mass_kg = catalogue.mass_kg * PartsVolume(resized) / PartsVolume(catalogue);
  if (catalogue.capacity_ml > 0)
    resized.capacity_ml = catalogue.capacity_ml * PartsVolume(resized) / PartsVolume(catalogue);
  return resized;
}

// A long tool: a handle box and a head (the ladle's head is a small bowl holding liquid).
ObjectKind Tool(std::string name, std::string zh, float handle_len, render::Mesh head,
                std::vector<CollisionPart> head_parts, float capacity_ml, Vector3f colour) {
  render::Mesh mesh = Shifted(render::Box({handle_len / 2, 0.008f, 0.006f}), {-handle_len / 2, 0, 0.006f});
  mesh.Append(head);
  std::vector<CollisionPart> parts = {BoxPart({handle_len / 2, 0.008f, 0.006f}, {-handle_len / 2, 0, 0.006f})};
  parts.insert(parts.end(), head_parts.begin(), head_parts.end());
  ObjectKind k =
      Solid(std::move(name), std::move(zh), Category::kTool, std::move(mesh), std::move(parts), 0.12f, 0.05f, colour);
  k.capacity_ml = capacity_ml;
  return k;
}

std::vector<ObjectKind> Build() {
  std::vector<ObjectKind> c;
  c.push_back(Vessel("bowl", "碗", 0.04f, 0.075f, 0.06f, 450, 0.25f, {0.15f, 0.15f, 0.17f}));
  c.push_back(Vessel("plate", "盘子", 0.07f, 0.11f, 0.018f, 0, 0.35f, {0.92f, 0.92f, 0.9f}));
  c.push_back(Vessel("pot", "锅", 0.11f, 0.12f, 0.13f, 4000, 1.2f, {0.55f, 0.57f, 0.6f}));
  c.push_back(Vessel("pan", "平底锅", 0.11f, 0.13f, 0.04f, 900, 0.9f, {0.2f, 0.2f, 0.22f}));
  c.push_back(Vessel("jug", "水壶", 0.055f, 0.05f, 0.2f, 1200, 0.4f, {0.7f, 0.85f, 0.95f}));
  c.push_back(Vessel("cup", "杯子", 0.035f, 0.042f, 0.095f, 300, 0.15f, {0.9f, 0.6f, 0.2f}));
  {  // the wine bottle: closed, a narrow neck, and pourable
    ObjectKind k = Bottle("wine_bottle", "酒瓶", 0.037f, 0.2f, 0.25f, 0.014f, 0.3f, 1.1f, {0.1f, 0.3f, 0.12f});
    k.capacity_ml = 750;
    k.rim_radius = 0.01f;
    c.push_back(k);
  }
  c.push_back(Block("cream_cheese", "奶油奶酪", {0.05f, 0.035f, 0.02f}, 0.25f, {0.95f, 0.95f, 0.85f}));
  c.push_back(Solid("cutting_board", "砧板", Category::kItem,
                    Shifted(render::Box({0.18f, 0.12f, 0.01f}), {0, 0, 0.01f}),
                    {BoxPart({0.18f, 0.12f, 0.01f}, {0, 0, 0.01f})}, 0.8f, 0.02f, {0.7f, 0.5f, 0.3f}));
  c.push_back(Tool("knife", "刀", 0.1f, Shifted(render::Box({0.07f, 0.015f, 0.002f}), {0.07f, 0, 0.006f}),
                   {BoxPart({0.07f, 0.015f, 0.002f}, {0.07f, 0, 0.006f})}, 0, {0.8f, 0.8f, 0.85f}));
  c.push_back(Tool("ladle", "汤勺", 0.22f,
                   Shifted(render::Lathe(VesselProfile(0.02f, 0.035f, 0.03f, 0.003f), 16), {0.03f, 0, 0}),
                   Shifted(VesselParts(0.03f, 0.03f, 0.003f, 0.003f), {0.03f, 0, 0}), 60, {0.75f, 0.75f, 0.78f}));
  c.push_back(Tool("spatula", "锅铲", 0.2f, Shifted(render::Box({0.04f, 0.035f, 0.003f}), {0.04f, 0, 0.003f}),
                   {BoxPart({0.04f, 0.035f, 0.003f}, {0.04f, 0, 0.003f})}, 0, {0.2f, 0.2f, 0.2f}));
  c.push_back(Solid("tomato", "番茄", Category::kIngredient, Shifted(render::Sphere(0.035f, 8, 12), {0, 0, 0.035f}),
                    {CylinderPart(0.03f, 0.035f, {0, 0, 0.035f})}, 0.12f, 0.07f, {0.85f, 0.12f, 0.1f}));
  {  // the carrot lies along x
    render::Mesh m = render::Lathe({{0, -0.08f}, {0.018f, -0.06f}, {0.022f, 0.08f}, {0, 0.08f}}, 12);
    for (auto& v : m.vertices) v = Vector3f(v.z(), v.y(), 0.022f - v.x());
    c.push_back(Solid("carrot", "胡萝卜", Category::kIngredient, std::move(m),
                      {BoxPart({0.08f, 0.02f, 0.022f}, {0, 0, 0.022f})}, 0.08f, 0.044f, {0.95f, 0.5f, 0.1f}));
  }
  c.push_back(Solid("onion", "洋葱", Category::kIngredient, Shifted(render::Sphere(0.04f, 8, 12), {0, 0, 0.04f}),
                    {CylinderPart(0.035f, 0.04f, {0, 0, 0.04f})}, 0.15f, 0.08f, {0.85f, 0.75f, 0.55f}));
  return c;
}

}  // namespace

float PartVolume(const CollisionPart& p) {
  const Eigen::Vector3f& h = p.half_extents;
  return p.type == CollisionPart::Type::kBox ? 8 * h.x() * h.y() * h.z() : 3.14159f * h.x() * h.x() * 2 * h.z();
}

const std::vector<ObjectKind>& Catalog() {
  static const std::vector<ObjectKind> catalog = Build();
  return catalog;
}

const ObjectKind& FindKind(const std::string& name) {
  return FindNamed(Catalog(), name, "object kind");
}

ObjectKind BoxKind(const std::string& name, const Vector3f& half_extents) {
  const ObjectKind& k = FindKind(name);
  return Like(k, Block(name, k.name_zh, half_extents, k.mass_kg, k.colour));
}

ObjectKind VesselKind(const std::string& name, float bottom_radius, float top_radius, float height) {
  const ObjectKind& k = FindKind(name);
  ObjectKind v = Like(k, Vessel(name, k.name_zh, bottom_radius, top_radius, height, 0, k.mass_kg, k.colour));
  return v;
}

ObjectKind BottleKind(const std::string& name, float body_radius, float shoulder, float neck, float neck_radius,
                      float height) {
  const ObjectKind& k = FindKind(name);
  ObjectKind b =
      Like(k, Bottle(name, k.name_zh, body_radius, shoulder, neck, neck_radius, height, k.mass_kg, k.colour));
  b.rim_radius = std::min(k.rim_radius, neck_radius);
  return b;
}

}  // namespace g2p::kitchen
