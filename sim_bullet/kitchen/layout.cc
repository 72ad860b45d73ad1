// The three kitchen layouts.
#include "sim_bullet/kitchen/layout.h"

#include <cmath>
#include <numbers>

#include "core/util/check.h"
#include "core/util/find_named.h"

namespace g2p::kitchen {
namespace {

using Eigen::Vector2f;
using Eigen::Vector3f;

constexpr float kCounterTop = 0.9f;  // metres: counter and stove tops
const Vector3f kWood(0.55f, 0.38f, 0.22f), kStone(0.75f, 0.74f, 0.7f), kSteel(0.6f, 0.62f, 0.65f),
    kWall(0.86f, 0.84f, 0.78f), kFloor(0.45f, 0.4f, 0.35f);

// A counter run along a direction, with its top region and spawn points along it.
void AddCounter(Layout& l, const std::string& name, const Vector3f& centre, const Vector3f& half) {
  l.fixtures.push_back({name, centre, half, kStone});
  const float top = centre.z() + half.z();
  l.regions.push_back({name, Vector3f(centre.x() - half.x(), centre.y() - half.y(), top - 0.01f),
                       Vector3f(centre.x() + half.x(), centre.y() + half.y(), top + 0.25f)});
  const bool along_x = half.x() > half.y();
  const float len = along_x ? half.x() : half.y();
  for (float t = -len + 0.15f; t <= len - 0.15f; t += 0.17f)
    l.spawn_points.push_back(along_x ? Vector3f(centre.x() + t, centre.y(), top)
                                     : Vector3f(centre.x(), centre.y() + t, top));
}

// A fixture sitting on a counter with a named region over it (stove, sink, board area).
void AddAppliance(Layout& l, const std::string& name, const Vector3f& centre, const Vector3f& half,
                  const Vector3f& colour) {
  l.fixtures.push_back({name, centre, half, colour});
  const float top = centre.z() + half.z();
  l.regions.push_back({name, Vector3f(centre.x() - half.x(), centre.y() - half.y(), top - 0.02f),
                       Vector3f(centre.x() + half.x(), centre.y() + half.y(), top + 0.3f)});
}

void AddRoom(Layout& l, float half_x, float half_y) {
  l.fixtures.push_back({"floor", Vector3f(0, 0, -0.02f), Vector3f(half_x, half_y, 0.02f), kFloor});
  l.fixtures.push_back({"wall_north", Vector3f(0, half_y, 1.3f), Vector3f(half_x, 0.02f, 1.3f), kWall});
  l.fixtures.push_back({"wall_south", Vector3f(0, -half_y, 1.3f), Vector3f(half_x, 0.02f, 1.3f), kWall});
  l.fixtures.push_back({"wall_east", Vector3f(half_x, 0, 1.3f), Vector3f(0.02f, half_y, 1.3f), kWall});
  l.fixtures.push_back({"wall_west", Vector3f(-half_x, 0, 1.3f), Vector3f(0.02f, half_y, 1.3f), kWall});
}

void AddShelfAndCabinet(Layout& l, const Vector3f& shelf, const Vector3f& cabinet) {
  l.fixtures.push_back({"shelf", shelf, Vector3f(0.12f, 0.45f, 0.015f), kWood});
  l.regions.push_back({"shelf", shelf - Vector3f(0.12f, 0.45f, 0.0f), shelf + Vector3f(0.12f, 0.45f, 0.3f)});
  // The wooden cabinet stands on the counter: its top is a surface of its own.
  l.fixtures.push_back({"cabinet", cabinet, Vector3f(0.14f, 0.2f, 0.18f), kWood});
  const float top = cabinet.z() + 0.18f;
  l.regions.push_back({"cabinet_top", Vector3f(cabinet.x() - 0.14f, cabinet.y() - 0.2f, top - 0.01f),
                       Vector3f(cabinet.x() + 0.14f, cabinet.y() + 0.2f, top + 0.25f)});
}

Station Facing(const std::string& name, const Vector3f& work, const Vector2f& from) {
  const Vector2f d = Vector2f(work.x(), work.y()) - from;
  return {name, from, std::atan2(d.y(), d.x()), work};
}

Layout Galley() {  // one long counter against the east wall
  Layout l{"galley", {}, {}, {}, {}};
  AddRoom(l, 2.5f, 2.0f);
  AddCounter(l, "counter", Vector3f(2.15f, 0, kCounterTop / 2), Vector3f(0.3f, 1.6f, kCounterTop / 2));
  AddAppliance(l, "stove", Vector3f(2.15f, -1.05f, kCounterTop + 0.01f), Vector3f(0.27f, 0.3f, 0.01f),
               {0.15f, 0.15f, 0.15f});
  AddAppliance(l, "sink", Vector3f(2.15f, 1.05f, kCounterTop + 0.005f), Vector3f(0.24f, 0.28f, 0.005f), kSteel);
  AddAppliance(l, "board_area", Vector3f(2.15f, 0.0f, kCounterTop + 0.002f), Vector3f(0.25f, 0.25f, 0.002f), kStone);
  AddShelfAndCabinet(l, Vector3f(2.35f, 0.3f, 1.45f), Vector3f(2.2f, 0.55f, kCounterTop + 0.18f));
  l.stations = {Facing("stove", {2.1f, -1.05f, kCounterTop}, {1.45f, -1.05f}),
                Facing("counter", {2.1f, 0, kCounterTop}, {1.45f, 0}),
                Facing("sink", {2.1f, 1.05f, kCounterTop}, {1.45f, 1.05f}),
                Facing("shelf", {2.3f, 0.3f, 1.45f}, {1.6f, 0.3f})};
  return l;
}

Layout LShape() {  // counters along the east and north walls, stove round the corner
  Layout l{"l_shape", {}, {}, {}, {}};
  AddRoom(l, 2.5f, 2.5f);
  AddCounter(l, "counter", Vector3f(2.15f, -0.4f, kCounterTop / 2), Vector3f(0.3f, 1.2f, kCounterTop / 2));
  AddCounter(l, "counter_north", Vector3f(0.6f, 2.15f, kCounterTop / 2), Vector3f(1.2f, 0.3f, kCounterTop / 2));
  AddAppliance(l, "stove", Vector3f(0.3f, 2.15f, kCounterTop + 0.01f), Vector3f(0.3f, 0.27f, 0.01f),
               {0.15f, 0.15f, 0.15f});
  AddAppliance(l, "sink", Vector3f(2.15f, -1.1f, kCounterTop + 0.005f), Vector3f(0.24f, 0.28f, 0.005f), kSteel);
  AddAppliance(l, "board_area", Vector3f(2.15f, 0.0f, kCounterTop + 0.002f), Vector3f(0.25f, 0.25f, 0.002f), kStone);
  AddShelfAndCabinet(l, Vector3f(2.35f, -0.6f, 1.45f), Vector3f(2.2f, 0.5f, kCounterTop + 0.18f));
  l.stations = {
      Facing("stove", {0.3f, 2.1f, kCounterTop}, {0.3f, 1.45f}), Facing("counter", {2.1f, 0, kCounterTop}, {1.45f, 0}),
      Facing("sink", {2.1f, -1.1f, kCounterTop}, {1.45f, -1.1f}), Facing("shelf", {2.3f, -0.6f, 1.45f}, {1.6f, -0.6f})};
  return l;
}

Layout Island() {  // a central island with the stove, sink on the wall counter
  Layout l{"island", {}, {}, {}, {}};
  AddRoom(l, 3.0f, 2.5f);
  AddCounter(l, "counter", Vector3f(0.0f, 0.0f, kCounterTop / 2), Vector3f(0.45f, 1.0f, kCounterTop / 2));
  AddCounter(l, "counter_wall", Vector3f(2.65f, 0.0f, kCounterTop / 2), Vector3f(0.3f, 1.5f, kCounterTop / 2));
  AddAppliance(l, "stove", Vector3f(0.0f, -0.6f, kCounterTop + 0.01f), Vector3f(0.3f, 0.3f, 0.01f),
               {0.15f, 0.15f, 0.15f});
  AddAppliance(l, "sink", Vector3f(2.65f, 0.6f, kCounterTop + 0.005f), Vector3f(0.24f, 0.28f, 0.005f), kSteel);
  AddAppliance(l, "board_area", Vector3f(0.0f, 0.3f, kCounterTop + 0.002f), Vector3f(0.25f, 0.25f, 0.002f), kStone);
  AddShelfAndCabinet(l, Vector3f(2.85f, -0.8f, 1.45f), Vector3f(2.7f, -0.8f, kCounterTop + 0.18f));
  l.stations = {Facing("stove", {0.0f, -0.6f, kCounterTop}, {-0.9f, -0.6f}),
                Facing("counter", {0, 0.3f, kCounterTop}, {-0.9f, 0.3f}),
                Facing("sink", {2.6f, 0.6f, kCounterTop}, {1.9f, 0.6f}),
                Facing("shelf", {2.8f, -0.8f, 1.45f}, {2.0f, -0.8f})};
  return l;
}

}  // namespace

const Region& Layout::region(const std::string& n) const {
  return FindNamed(regions, n, "region of layout '" + name + "'");
}

const Station& Layout::station(const std::string& n) const {
  return FindNamed(stations, n, "station of layout '" + name + "'");
}

const std::vector<Layout>& Layouts() {
  static const std::vector<Layout> layouts = {Galley(), LShape(), Island()};
  return layouts;
}

const Layout& FindLayout(const std::string& name) {
  return FindNamed(Layouts(), name, "kitchen layout");
}

}  // namespace g2p::kitchen
