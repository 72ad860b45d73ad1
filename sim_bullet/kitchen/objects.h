// The interactable objects of the Project Kitchen replica: a catalogue of kinds (visual mesh,
// compound collision, mass, vessel capacity), instantiated with per-object size and colour.
// Object frames have their origin at the bottom centre, +z up.
#pragma once

#include <Eigen/Geometry>
#include <memory>
#include <string>
#include <vector>

#include "sim_bullet/render/mesh.h"

namespace g2p::kitchen {

// One convex piece of an object's collision shape, in the object frame.
struct CollisionPart {
  enum class Type { kBox, kCylinder } type = Type::kBox;
  Eigen::Vector3f half_extents = Eigen::Vector3f::Zero();  // box; cylinder: (radius, radius, half height)
  Eigen::Isometry3f pose = Eigen::Isometry3f::Identity();
};

enum class Category { kVessel, kTool, kIngredient, kItem };

struct ObjectKind {
  std::string name;     // "bowl"
  std::string name_zh;  // "碗", for the bilingual prompts
  Category category = Category::kItem;
  render::Mesh mesh;
  std::vector<CollisionPart> parts;
  float mass_kg = 0.2f;
  float capacity_ml = 0.0f;  // vessels (and the ladle's bowl)
  float rim_radius = 0.0f;   // vessels: opening radius; liquid leaves over the rim
  float height = 0.0f;       // top of the object above its origin
  Eigen::Vector3f colour = Eigen::Vector3f(0.7f, 0.7f, 0.7f);
  bool graspable = true;
};

// Every kind, built once (15 kinds: bowl, plate, pot, pan, jug, cup, wine_bottle,
// cream_cheese, cutting_board, knife, ladle, spatula, tomato, carrot, onion).
const std::vector<ObjectKind>& Catalog();
const ObjectKind& FindKind(const std::string& name);  // throws, listing the kinds, if unknown

float PartVolume(const CollisionPart& p);  // m³

// Kinds of other proportions than the catalogue's, named and coloured as the catalogue kind
// they stand for, with its density (a task replica's objects: LIBERO's cream cheese is not a
// real one's size). Sizes in metres, origin at the bottom centre.
ObjectKind BoxKind(const std::string& name, const Eigen::Vector3f& half_extents);
ObjectKind VesselKind(const std::string& name, float bottom_radius, float top_radius, float height);
// A closed bottle: a cylindrical body up to `shoulder`, tapering to a neck that begins at `neck`
// and ends at `height` (its collision: the body and the neck, the shoulder within the neck's).
ObjectKind BottleKind(const std::string& name, float body_radius, float shoulder, float neck, float neck_radius,
                      float height);

// A placed object: a kind, a uniform scale and a colour.
struct ObjectSpec {
  std::string kind;
  // This object's own proportions (a *Kind above, named `kind`); null: the catalogue's.
  std::shared_ptr<const ObjectKind> shape;
  float scale = 1.0f;
  Eigen::Vector3f colour = Eigen::Vector3f(0.7f, 0.7f, 0.7f);
  Eigen::Isometry3f pose = Eigen::Isometry3f::Identity();  // initial, world
};

}  // namespace g2p::kitchen
