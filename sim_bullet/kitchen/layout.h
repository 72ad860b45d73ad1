// Kitchen layouts: static fixtures (floor, walls, counters, stove, sink, shelves, cabinet),
// named surface regions that spatial predicates test against, and the stations a player walks
// between. At least three layouts ship; a layout is data, so more are a table entry away.
#pragma once

#include <Eigen/Geometry>
#include <string>
#include <vector>

namespace g2p::kitchen {

struct Fixture {
  std::string name;
  Eigen::Vector3f centre, half_extents;  // axis-aligned box, world
  Eigen::Vector3f colour;
};

// A region of space, axis-aligned: "on the stove" is the box just above the burner.
struct Region {
  std::string name;
  Eigen::Vector3f min, max;
  bool Contains(const Eigen::Vector3f& p) const {
    return (p.array() >= min.array()).all() && (p.array() <= max.array()).all();
  }
};

struct Station {
  std::string name;
  Eigen::Vector2f stand;  // where the player stands (floor, xy)
  float yaw;              // facing direction, radians about +z
  Eigen::Vector3f work;   // a point on the surface in front of the player
};

struct Layout {
  std::string name;
  std::vector<Fixture> fixtures;
  std::vector<Region> regions;                            // counter, stove, sink, shelf, cabinet_top, board_area
  std::vector<Station> stations;                          // counter, stove, sink, shelf
  const Region& region(const std::string& name) const;    // throws, listing, if unknown
  const Station& station(const std::string& name) const;  // likewise
  // Free spots on surfaces where objects start, ordered, for seeded placement.
  std::vector<Eigen::Vector3f> spawn_points;
};

const std::vector<Layout>& Layouts();  // "galley", "l_shape", "island"
const Layout& FindLayout(const std::string& name);

}  // namespace g2p::kitchen
