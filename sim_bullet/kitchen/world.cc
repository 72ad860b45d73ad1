// The kitchen's Bullet world.
#include "sim_bullet/kitchen/world.h"

#include <btBulletDynamicsCommon.h>

#include <algorithm>
#include <cmath>

#include "core/util/check.h"

namespace g2p::kitchen {
namespace {

btVector3 Bt(const Eigen::Vector3f& v) {
  return btVector3(v.x(), v.y(), v.z());
}
Eigen::Vector3f Ei(const btVector3& v) {
  return Eigen::Vector3f(v.x(), v.y(), v.z());
}
btTransform Bt(const Eigen::Isometry3f& t) {
  const Eigen::Quaternionf q(t.linear());
  return btTransform(btQuaternion(q.x(), q.y(), q.z(), q.w()), Bt(t.translation()));
}
Eigen::Isometry3f Ei(const btTransform& t) {
  const btQuaternion q = t.getRotation();
  Eigen::Isometry3f out = Eigen::Isometry3f::Identity();
  out.linear() = Eigen::Quaternionf(q.w(), q.x(), q.y(), q.z()).normalized().toRotationMatrix();
  out.translation() = Ei(t.getOrigin());
  return out;
}

}  // namespace

struct KitchenWorld::Bullet {
  btDefaultCollisionConfiguration config;
  btCollisionDispatcher dispatcher{&config};
  btDbvtBroadphase broadphase;
  btSequentialImpulseConstraintSolver solver;
  btDiscreteDynamicsWorld world{&dispatcher, &broadphase, &solver, &config};
  std::vector<std::unique_ptr<btCollisionShape>> shapes;  // owned, including compound children
  std::vector<std::unique_ptr<btRigidBody>> fixtures, bodies, boxes;
  std::vector<Eigen::Vector3f> com;  // per object: centre of mass in the object frame
  std::vector<float> mass;
  std::vector<bool> held;
  std::vector<Eigen::Isometry3f> last_held;  // for the release velocity
  std::vector<Eigen::Vector3f> held_velocity;

  btCollisionShape* Own(std::unique_ptr<btCollisionShape> s) {
    shapes.push_back(std::move(s));
    return shapes.back().get();
  }
};

KitchenWorld::KitchenWorld(const Layout& layout, std::vector<ObjectSpec> objects)
    : layout_(layout), specs_(std::move(objects)), bullet_(std::make_unique<Bullet>()) {
  Bullet& b = *bullet_;
  b.world.setGravity(btVector3(0, 0, -9.81f));
  // 6 solver iterations instead of 10: resting stacks stay put (tests) at 120 Hz, and play
  // needs the time (measured: 90× → ~130× real time).
  b.world.getSolverInfo().m_numIterations = 6;
  for (const Fixture& f : layout_.fixtures) {
    btCollisionShape* shape = b.Own(std::make_unique<btBoxShape>(Bt(f.half_extents)));
    shape->setMargin(0.004f);
    btRigidBody::btRigidBodyConstructionInfo info(0.0f, nullptr, shape);
    info.m_startWorldTransform.setIdentity();
    info.m_startWorldTransform.setOrigin(Bt(f.centre));
    info.m_friction = 0.9f;
    b.fixtures.push_back(std::make_unique<btRigidBody>(info));
    b.world.addRigidBody(b.fixtures.back().get());
    fixture_meshes_.push_back(render::Box(f.half_extents));
  }
  for (const ObjectSpec& s : specs_) {
    G2P_CHECK(!s.shape || s.shape->name == s.kind, "object shape '", s.shape ? s.shape->name : "", "' for kind '",
              s.kind, "'");
    const ObjectKind& k = s.shape ? *s.shape : FindKind(s.kind);
    kinds_.push_back(&k);
    render::Mesh mesh = k.mesh;
    for (auto& v : mesh.vertices) v *= s.scale;
    meshes_.push_back(std::move(mesh));
    // Centre of mass: the parts' volume-weighted centroid, so vessels tip where they should.
    Eigen::Vector3f com = Eigen::Vector3f::Zero();
    float volume = 0;
    for (const CollisionPart& p : k.parts) {
      com += PartVolume(p) * p.pose.translation() * s.scale;
      volume += PartVolume(p);
    }
    com /= volume;
    auto compound = std::make_unique<btCompoundShape>();
    for (const CollisionPart& p : k.parts) {
      const Eigen::Vector3f h = p.half_extents * s.scale;
      btCollisionShape* child = p.type == CollisionPart::Type::kBox
                                    ? b.Own(std::make_unique<btBoxShape>(Bt(h)))
                                    : b.Own(std::make_unique<btCylinderShapeZ>(btVector3(h.x(), h.y(), h.z())));
      // Bullet's default 4 cm margin is larger than a bowl's base or a knife's blade, which
      // then float on it; kitchen parts get a margin under a fifth of their thinnest side.
      child->setMargin(std::min(0.004f, 0.2f * h.minCoeff()));
      Eigen::Isometry3f local = p.pose;
      local.translation() = p.pose.translation() * s.scale - com;
      compound->addChildShape(Bt(local), child);
    }
    const float mass = k.mass_kg * s.scale * s.scale * s.scale;
    btVector3 inertia;
    compound->calculateLocalInertia(mass, inertia);
    btCollisionShape* shape = b.Own(std::move(compound));
    btRigidBody::btRigidBodyConstructionInfo info(mass, nullptr, shape, inertia);
    info.m_startWorldTransform = Bt(s.pose * Eigen::Translation3f(com));
    info.m_friction = 0.8f;
    info.m_linearDamping = 0.05f;
    info.m_rollingFriction = 0.01f;  // keeps a cup on its side from rolling off the counter
    info.m_angularDamping = 0.2f;
    b.bodies.push_back(std::make_unique<btRigidBody>(info));
    b.bodies.back()->setActivationState(DISABLE_DEACTIVATION);
    // Continuous collision: a falling tomato moves 7 mm per substep, more than a bowl's base.
    float thinnest = 1.0f;
    for (const CollisionPart& p : k.parts) thinnest = std::min(thinnest, 2.0f * p.half_extents.minCoeff() * s.scale);
    const float size = std::max(0.01f, (k.height > 0 ? k.height : 0.05f) * s.scale);
    b.bodies.back()->setCcdMotionThreshold(std::max(0.002f, 0.5f * thinnest));
    b.bodies.back()->setCcdSweptSphereRadius(0.2f * size);  // sleeping bodies would freeze mid-air when a support moves
    b.world.addRigidBody(b.bodies.back().get());
    b.com.push_back(com);
    b.mass.push_back(mass);
    b.held.push_back(false);
    b.last_held.push_back(s.pose);
    b.held_velocity.push_back(Eigen::Vector3f::Zero());
  }
}

KitchenWorld::~KitchenWorld() {
  for (auto& body : bullet_->boxes) bullet_->world.removeRigidBody(body.get());
  for (auto& body : bullet_->bodies) bullet_->world.removeRigidBody(body.get());
  for (auto& body : bullet_->fixtures) bullet_->world.removeRigidBody(body.get());
}

void KitchenWorld::Step(double seconds) {
  const double dt = 1.0 / kPhysicsHz;
  const int steps = std::max(1, static_cast<int>(std::lround(seconds * kPhysicsHz)));
  for (int i = 0; i < steps; ++i)
    bullet_->world.stepSimulation(static_cast<btScalar>(dt), 0, static_cast<btScalar>(dt));
  time_ += steps * dt;
  RespawnFallen();
}

void KitchenWorld::RespawnFallen() {
  // Games put back what leaves the playable space; without it a plate knocked through a gap
  // falls for ever and players walk off to grasp it 30 m below the floor.
  for (int i = 0; i < objects(); ++i) {
    btRigidBody& body = *bullet_->bodies[i];
    if (bullet_->held[i] || body.getWorldTransform().getOrigin().z() > kFallenBelowZ) continue;
    body.setWorldTransform(Bt(specs_[i].pose * Eigen::Translation3f(bullet_->com[i])));
    body.setInterpolationWorldTransform(body.getWorldTransform());
    body.setLinearVelocity(btVector3(0, 0, 0));
    body.setAngularVelocity(btVector3(0, 0, 0));
    ++respawns_;
  }
}

int KitchenWorld::Find(const std::string& kind, int nth) const {
  for (int i = 0; i < objects(); ++i)
    if (specs_[i].kind == kind && nth-- == 0) return i;
  return -1;
}

Eigen::Isometry3f KitchenWorld::Pose(int i) const {
  G2P_CHECK(i >= 0 && i < objects(), i, objects());
  return Ei(bullet_->bodies[i]->getWorldTransform()) * Eigen::Translation3f(-bullet_->com[i]);
}

Eigen::Vector3f KitchenWorld::Velocity(int i) const {
  return Ei(bullet_->bodies[i]->getLinearVelocity());
}

void KitchenWorld::Hold(int i, const Eigen::Isometry3f& pose) {
  Bullet& b = *bullet_;
  btRigidBody& body = *b.bodies[i];
  if (!b.held[i]) {
    body.setCollisionFlags(body.getCollisionFlags() | btCollisionObject::CF_KINEMATIC_OBJECT);
    body.setMassProps(0.0f, btVector3(0, 0, 0));
    body.setLinearVelocity(btVector3(0, 0, 0));
    body.setAngularVelocity(btVector3(0, 0, 0));
    body.setActivationState(DISABLE_DEACTIVATION);  // a held object is always awake, and wakes what it touches
    if (kinds_[i]->category == Category::kTool) {
      // A held tool works inside containers; its straight stand-in for a bent neck would sweep
      // their walls and shove them away. It collides with the static kitchen only.
      btBroadphaseProxy* proxy = body.getBroadphaseHandle();
      proxy->m_collisionFilterMask = btBroadphaseProxy::StaticFilter;
      b.world.getBroadphase()->getOverlappingPairCache()->cleanProxyFromPairs(proxy, b.world.getDispatcher());
    }
    b.held[i] = true;
    b.last_held[i] = pose;
  }
  // Hands move at the 30 Hz tick, so successive holds are 1/30 s apart.
  b.held_velocity[i] = (pose.translation() - b.last_held[i].translation()) * 30.0f;
  b.last_held[i] = pose;
  const btTransform t = Bt(pose * Eigen::Translation3f(b.com[i]));
  body.setWorldTransform(t);
  body.setInterpolationWorldTransform(t);
}

void KitchenWorld::Release(int i) {
  Bullet& b = *bullet_;
  if (!b.held[i]) return;
  btRigidBody& body = *b.bodies[i];
  body.setCollisionFlags(body.getCollisionFlags() & ~btCollisionObject::CF_KINEMATIC_OBJECT);
  btVector3 inertia;
  body.getCollisionShape()->calculateLocalInertia(b.mass[i], inertia);
  body.setMassProps(b.mass[i], inertia);
  body.updateInertiaTensor();
  body.setLinearVelocity(Bt(b.held_velocity[i]));
  body.setAngularVelocity(btVector3(0, 0, 0));
  body.getBroadphaseHandle()->m_collisionFilterMask = btBroadphaseProxy::AllFilter;
  body.forceActivationState(ACTIVE_TAG);
  body.activate(true);
  b.held[i] = false;
}

int KitchenWorld::AddKinematicBox(const Eigen::Vector3f& half_extents) {
  Bullet& b = *bullet_;
  btCollisionShape* shape = b.Own(std::make_unique<btBoxShape>(Bt(half_extents)));
  shape->setMargin(std::min(0.002f, 0.2f * half_extents.minCoeff()));
  btRigidBody::btRigidBodyConstructionInfo info(0.0f, nullptr, shape);
  info.m_friction = 1.0f;
  b.boxes.push_back(std::make_unique<btRigidBody>(info));
  btRigidBody& body = *b.boxes.back();
  body.setCollisionFlags(body.getCollisionFlags() | btCollisionObject::CF_KINEMATIC_OBJECT);
  body.setActivationState(DISABLE_DEACTIVATION);
  b.world.addRigidBody(&body);
  return static_cast<int>(b.boxes.size()) - 1;
}

void KitchenWorld::MoveKinematic(int box, const Eigen::Isometry3f& pose) {
  // Only the world transform: Bullet derives the box's velocity from the interpolation
  // transform it saved last step, so a moving finger pushes rather than teleports.
  bullet_->boxes.at(box)->setWorldTransform(Bt(pose));
}

bool KitchenWorld::Touch(const void* a, const void* b, float slop, const Eigen::Vector3f* axis, float min_cos) const {
  btCollisionDispatcher& d = const_cast<btCollisionDispatcher&>(bullet_->dispatcher);
  for (int m = 0; m < d.getNumManifolds(); ++m) {
    const btPersistentManifold* pm = d.getManifoldByIndexInternal(m);
    const void *x = pm->getBody0(), *y = pm->getBody1();
    if (!((x == a && y == b) || (x == b && y == a))) continue;
    for (int c = 0; c < pm->getNumContacts(); ++c) {
      const btManifoldPoint& p = pm->getContactPoint(c);
      if (p.getDistance() < slop && (!axis || std::abs(Ei(p.m_normalWorldOnB).dot(*axis)) >= min_cos)) return true;
    }
  }
  return false;
}

bool KitchenWorld::BoxTouches(int box, int object, const Eigen::Vector3f& axis, float min_cos, float slop) const {
  return Touch(bullet_->boxes.at(box).get(), bullet_->bodies.at(object).get(), slop, &axis, min_cos);
}

bool KitchenWorld::ObjectsTouch(int a, int b, float slop) const {
  return Touch(bullet_->bodies.at(a).get(), bullet_->bodies.at(b).get(), slop);
}

bool KitchenWorld::TouchesFixture(int object, const std::string& fixture, float slop) const {
  for (size_t k = 0; k < layout_.fixtures.size(); ++k)
    if (layout_.fixtures[k].name == fixture &&
        Touch(bullet_->bodies.at(object).get(), bullet_->fixtures[k].get(), slop))
      return true;
  return false;
}

bool KitchenWorld::held(int i) const {
  return bullet_->held[i];
}

std::vector<render::Instance> KitchenWorld::Scene() const {
  std::vector<render::Instance> scene;
  for (size_t k = 0; k < layout_.fixtures.size(); ++k) {
    render::Instance inst;
    inst.mesh = &fixture_meshes_[k];
    inst.pose = Eigen::Isometry3f(Eigen::Translation3f(layout_.fixtures[k].centre));
    inst.colour = layout_.fixtures[k].colour;
    inst.id = 1000 + static_cast<int32_t>(k);
    scene.push_back(inst);
  }
  for (int i = 0; i < objects(); ++i) {
    render::Instance inst;
    inst.mesh = &meshes_[i];
    inst.pose = Pose(i);
    inst.colour = specs_[i].colour;
    inst.id = i;
    scene.push_back(inst);
  }
  return scene;
}

}  // namespace g2p::kitchen
