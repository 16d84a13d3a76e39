#include "sim/floor.hpp"

#include <BulletCollision/CollisionDispatch/btCollisionObject.h>
#include <BulletCollision/CollisionDispatch/btCollisionWorld.h>
#include <BulletCollision/CollisionDispatch/btManifoldResult.h>
#include <BulletCollision/CollisionShapes/btBoxShape.h>
#include <BulletCollision/CollisionShapes/btHeightfieldTerrainShape.h>
#include <BulletCollision/CollisionShapes/btStaticPlaneShape.h>
#include <BulletCollision/NarrowPhaseCollision/btPersistentManifold.h>

#include "sim/random_streams.hpp"
#include "sim/uses.hpp"

namespace gaitcoach::sim {
namespace {

// Half the side of the box floor: far beyond any course.
constexpr double kBoxFloorHalfM = 100.0;

}  // namespace

double Floor::point_stiffness_npm(const FloorConfig& carpet, const SoleConfig& sole) {
  return carpet.stiffness_npm_per_m2 * carpet.sole_area_m2 / sole.points_per_sole();
}

double Floor::point_damping_nspm(const FloorConfig& carpet, const SoleConfig& sole) {
  return carpet.damping_nspm_per_m2 * carpet.sole_area_m2 / sole.points_per_sole();
}

Floor::Floor(const FloorConfig& carpet, const SoleConfig& sole, const UncertaintyConfig& u,
             std::uint64_t seed) {
  const double floor_factor = u.factor(u.floor);
  if (floor_factor > 0 && u.floor.amplitude_m > 0) {
    auto rng = source_stream(seed, "uneven_floor");
    height_field_ = HeightField::generate(u.floor, u.area, floor_factor * u.floor.amplitude_m, rng);
  }
  const double patch_factor = u.factor(u.friction_patches);
  if (patch_factor > 0 && u.friction_patches.variation > 0) {
    auto rng = source_stream(seed, "friction_patches");
    patches_ = FrictionPatches::generate(u.friction_patches, u.area,
                                         patch_factor * u.friction_patches.variation, rng);
  }

  auto add_object = [&](std::unique_ptr<btCollisionShape> shape, const btTransform& pose) {
    auto object = std::make_unique<btCollisionObject>();
    object->setCollisionShape(shape.get());
    object->setWorldTransform(pose);
    object->setFriction(carpet.friction);
    object->setRollingFriction(carpet.rolling_friction);
    object->setSpinningFriction(carpet.spinning_friction);
    object->setRestitution(0.0);
    object->setContactStiffnessAndDamping(point_stiffness_npm(carpet, sole),
                                          point_damping_nspm(carpet, sole));
    shapes_.push_back(std::move(shape));
    objects_.push_back(std::move(object));
  };

  // A flat floor: the plane, or a box whose top face is the plane (pybullet's own plane is a
  // 200 x 200 x 10 m box), against which a box clips face to face.
  auto add_flat = [&](double height_m) {
    if (sole.contact == SoleContact::kBoxFloor) {
      add_object(std::make_unique<btBoxShape>(btVector3(kBoxFloorHalfM, kBoxFloorHalfM, 5.0)),
                 btTransform(btQuaternion::getIdentity(), btVector3(0, 0, height_m - 5.0)));
    } else {
      add_object(std::make_unique<btStaticPlaneShape>(btVector3(0, 0, 1), height_m),
                 btTransform::getIdentity());
    }
  };
  if (!height_field_) {
    add_flat(0.0);
    return;
  }
  const HeightField& h = *height_field_;
  auto terrain = std::make_unique<btHeightfieldTerrainShape>(
      h.columns(), h.rows(), h.heights_m().data(), h.min_m(), h.max_m(), 2, false);
  terrain->setLocalScaling(btVector3(h.spacing_m(), h.spacing_m(), 1.0));
  // Triangles' margins grow outwards and would lift the robot; the feet carry a millimetre.
  terrain->setMargin(0.0);
  // Bullet centres the shape on its bounding box.
  const btVector3 centre(0.5 * (h.x0_m() + h.x_max_m()), 0.5 * (h.y0_m() + h.y_max_m()),
                         0.5 * (h.min_m() + h.max_m()));
  add_object(std::move(terrain), btTransform(btQuaternion::getIdentity(), centre));
  add_flat(h.min_m() - kOuterFloorDropM);
}

Floor::~Floor() = default;

void Floor::add_to(btCollisionWorld& world) {
  for (const auto& o : objects_) {
    world.addCollisionObject(o.get(), btBroadphaseProxy::StaticFilter,
                             btBroadphaseProxy::AllFilter ^ btBroadphaseProxy::StaticFilter);
  }
}

void Floor::remove_from(btCollisionWorld& world) {
  for (const auto& o : objects_) world.removeCollisionObject(o.get());
}

bool Floor::is_floor(const btCollisionObject* object) const {
  for (const auto& o : objects_) {
    if (o.get() == object) return true;
  }
  return false;
}

double Floor::height_m(double x_m, double y_m) const {
  if (!height_field_) return 0.0;
  const HeightField& h = *height_field_;
  if (x_m < h.x0_m() || x_m > h.x_max_m() || y_m < h.y0_m() || y_m > h.y_max_m()) {
    return h.min_m() - kOuterFloorDropM;
  }
  return h.height_m(x_m, y_m);
}

double Floor::highest_m(double x_lo_m, double x_hi_m, double y_lo_m, double y_hi_m) const {
  if (!height_field_) return 0.0;
  const HeightField& h = *height_field_;
  if (x_hi_m < h.x0_m() || x_lo_m > h.x_max_m() || y_hi_m < h.y0_m() || y_lo_m > h.y_max_m()) {
    return h.min_m() - kOuterFloorDropM;
  }
  return h.highest_m(x_lo_m, x_hi_m, y_lo_m, y_hi_m);
}

double Floor::friction_factor(double x_m, double y_m) const {
  return patches_ ? patches_->factor_at(x_m, y_m) : 1.0;
}

void Floor::apply_patch_friction(btDispatcher& dispatcher) const {
  if (!patches_) return;
  const int manifolds = dispatcher.getNumManifolds();
  for (int m = 0; m < manifolds; ++m) {
    btPersistentManifold* manifold = dispatcher.getManifoldByIndexInternal(m);
    const btCollisionObject* a = manifold->getBody0();
    const btCollisionObject* b = manifold->getBody1();
    const bool a_floor = is_floor(a);
    if (!a_floor && !is_floor(b)) continue;
    const double friction = btManifoldResult::calculateCombinedFriction(a, b);
    // Bullet mixes each body's sliding coefficient into the spinning and rolling ones: a patch
    // scales all three, as a carpet of that friction would.
    const double spinning = btManifoldResult::calculateCombinedSpinningFriction(a, b);
    const double rolling = btManifoldResult::calculateCombinedRollingFriction(a, b);
    for (int c = 0; c < manifold->getNumContacts(); ++c) {
      btManifoldPoint& pt = manifold->getContactPoint(c);
      const btVector3& on_floor = a_floor ? pt.getPositionWorldOnA() : pt.getPositionWorldOnB();
      const double f = patches_->factor_at(on_floor.x(), on_floor.y());
      pt.m_combinedFriction = friction * f;
      pt.m_combinedSpinningFriction = spinning * f;
      pt.m_combinedRollingFriction = rolling * f;
    }
  }
}

}  // namespace gaitcoach::sim
