#include "sim/sim_robot.hpp"

#include <BulletCollision/CollisionShapes/btBoxShape.h>
#include <BulletCollision/CollisionShapes/btCapsuleShape.h>
#include <BulletCollision/CollisionShapes/btCompoundShape.h>
#include <BulletCollision/CollisionShapes/btConvexHullShape.h>
#include <BulletCollision/CollisionShapes/btCylinderShape.h>
#include <BulletCollision/CollisionShapes/btSphereShape.h>
#include <BulletCollision/CollisionShapes/btStaticPlaneShape.h>
#include <BulletDynamics/Featherstone/btMultiBody.h>
#include <BulletDynamics/Featherstone/btMultiBodyConstraintSolver.h>
#include <BulletDynamics/Featherstone/btMultiBodyDynamicsWorld.h>
#include <BulletDynamics/Featherstone/btMultiBodyGearConstraint.h>
#include <BulletDynamics/Featherstone/btMultiBodyJointLimitConstraint.h>
#include <BulletDynamics/Featherstone/btMultiBodyLinkCollider.h>
#include <btBulletDynamicsCommon.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <optional>
#include <random>

#include "robot/error.hpp"
#include "robot/io/fnv1a.hpp"
#include "sim/articulation.hpp"
#include "sim/engine_neutral.hpp"
#include "sim/floor.hpp"
#include "sim/mass_error.hpp"
#include "sim/push_schedule.hpp"
#include "sim/random_streams.hpp"
#include "sim/servo_error.hpp"
#include "sim/servo_law.hpp"
#include "sim/sole_geometry.hpp"
#include "sim/torso_attitude.hpp"
#include "sim/uncertainty.hpp"
#include "sim/uses.hpp"

namespace gaitcoach::sim {
namespace {

btVector3 bt(const Eigen::Vector3d& v) {
  return btVector3(v.x(), v.y(), v.z());
}
Eigen::Vector3d eig(const btVector3& v) {
  return Eigen::Vector3d(v.x(), v.y(), v.z());
}
btTransform bt(const Eigen::Isometry3d& t) {
  const Eigen::Quaterniond q(t.linear());
  return btTransform(btQuaternion(q.x(), q.y(), q.z(), q.w()), bt(t.translation()));
}
Eigen::Isometry3d eig(const btTransform& t) {
  Eigen::Isometry3d out = Eigen::Isometry3d::Identity();
  const btQuaternion q = t.getRotation();
  out.linear() = Eigen::Quaterniond(q.w(), q.x(), q.y(), q.z()).toRotationMatrix();
  out.translation() = eig(t.getOrigin());
  return out;
}

// Bullet 3.24 drops a gear constraint between links that have no collider (the pelvis links)
// from its islands, silently: the two HipYawPitch angles then drift apart. The whole robot is
// one island, so the constraint belongs to the base's.
class CoupledHipConstraint : public btMultiBodyGearConstraint {
 public:
  using btMultiBodyGearConstraint::btMultiBodyGearConstraint;
  int getIslandIdA() const override { return island(); }
  int getIslandIdB() const override { return island(); }

 private:
  int island() const {
    const btMultiBodyLinkCollider* base = m_bodyA->getBaseCollider();
    if (base) return base->getIslandTag();
    for (int i = 0; i < m_bodyA->getNumLinks(); ++i) {
      if (m_bodyA->getLinkCollider(i)) return m_bodyA->getLinkCollider(i)->getIslandTag();
    }
    return -1;
  }
};

// Patch friction has to be set between Bullet's collision detection, which resets each
// contact's friction, and its solver: a hook at the start of the solve, per world (Bullet's
// contact-added callback is one global for every world in the process).
class FloorFrictionWorld : public btMultiBodyDynamicsWorld {
 public:
  using btMultiBodyDynamicsWorld::btMultiBodyDynamicsWorld;
  const Floor* floor = nullptr;
  void solveConstraints(btContactSolverInfo& info) override {
    if (floor != nullptr) floor->apply_patch_friction(*getDispatcher());
    btMultiBodyDynamicsWorld::solveConstraints(info);
  }
};

}  // namespace

struct SimRobot::Impl : EngineNeutralNao {
  Articulation art;

  std::unique_ptr<btDefaultCollisionConfiguration> collision_config;
  std::unique_ptr<btCollisionDispatcher> dispatcher;
  std::unique_ptr<btDbvtBroadphase> broadphase;
  std::unique_ptr<btMultiBodyConstraintSolver> solver;
  std::unique_ptr<FloorFrictionWorld> world;
  std::vector<std::unique_ptr<btCollisionShape>> shapes;
  std::vector<std::unique_ptr<btMultiBodyLinkCollider>> colliders;
  std::vector<std::unique_ptr<btMultiBodyConstraint>> constraints;
  std::unique_ptr<Floor> floor;
  std::unique_ptr<btMultiBody> body;

  // Bullet link index per Nao joint (-1: not simulated).
  JointArray<int> link_of_joint{};

  Impl(const RobotModel& model, const SimConfig& cfg);
  ~Impl();
  Impl(const Impl&) = delete;
  Impl& operator=(const Impl&) = delete;
  void build(const RobotModel& model);
  void locate_feet(const RobotModel& model);
  std::vector<CollisionShape> foot_shapes(int foot,
                                          const std::vector<CollisionShape>& shapes) const;
  void apply_servo_torques();
  void accumulate_fsr();
  void step_cycle();
  SensorFrame sense();
  Eigen::Isometry3d body_world(int b) const;  // body frame (not COM) in the world
  std::array<Eigen::Isometry3d, 2> foot_bodies_world() const {
    return {body_world(feet[0].body), body_world(feet[1].body)};
  }
  double joint_position(Joint j) const;
  JointArray<double> joint_positions() const;
};

SimRobot::Impl::Impl(const RobotModel& model, const SimConfig& cfg) : EngineNeutralNao(cfg) {
  build(model);
}

// Bullet's worlds do not own what is added to them, and their destructor still touches it.
SimRobot::Impl::~Impl() {
  if (!world) return;
  for (auto& c : constraints) world->removeMultiBodyConstraint(c.get());
  if (body) world->removeMultiBody(body.get());
  for (auto& c : colliders) world->removeCollisionObject(c.get());
  if (floor) floor->remove_from(*world);
}

void SimRobot::Impl::build(const RobotModel& model) {
  const ServoConfig& sc = config.servo;
  const JointArray<double> armature = servo_armature(sc);
  {
    auto mass_rng = source_stream(config.seed, "mass");
    const UncertaintyConfig& u = config.uncertainty;
    art = u.factor(u.mass) > 0
              ? build_articulation(perturb_masses(model, u.mass, u.factor(u.mass), mass_rng),
                                   armature)
              : build_articulation(model, armature);
  }
  for (const auto& info : joint_table()) {
    if (info.joint == RHipYawPitch || info.joint == LHand || info.joint == RHand) continue;
    if (art.body_of_joint[info.joint] < 0) {
      throw InputError(model.source + ": the model lacks the Nao joint '" + std::string(info.name) +
                       "' that the simulation drives");
    }
  }

  locate_feet(model);
  collision_config = std::make_unique<btDefaultCollisionConfiguration>();
  // Bullet's box-on-plane test finds one point a step; perturbing the box in 5 x 5 directions
  // finds all four corners from the first step (3 x 3, the documented value, often misses).
  if (config.sole.contact == SoleContact::kMultipoint) {
    collision_config->setPlaneConvexMultipointIterations(5, 5);
  }
  dispatcher = std::make_unique<btCollisionDispatcher>(collision_config.get());
  broadphase = std::make_unique<btDbvtBroadphase>();
  solver = std::make_unique<btMultiBodyConstraintSolver>();
  world = std::make_unique<FloorFrictionWorld>(dispatcher.get(), broadphase.get(), solver.get(),
                                               collision_config.get());
  world->setGravity(btVector3(0, 0, -kGravity));
  world->getSolverInfo().m_numIterations = config.solver_iterations;
  world->getDispatchInfo().m_deterministicOverlappingPairs = true;

  // Floor: the carpet plane, or the uneven floor in its place.
  floor = std::make_unique<Floor>(config.floor, config.sole, config.uncertainty, config.seed);
  floor->add_to(*world);
  if (floor->has_patches()) world->floor = floor.get();

  const int num_links = static_cast<int>(art.bodies.size()) - 1;
  const SimBody& base = art.bodies[0];
  body = std::make_unique<btMultiBody>(num_links, base.mass_kg, bt(base.principal_inertia_kgm2),
                                       false, false);
  total_mass = base.mass_kg;
  for (int i = 0; i < num_links; ++i) {
    const SimBody& b = art.bodies[static_cast<std::size_t>(i + 1)];
    const SimBody& p = art.bodies[static_cast<std::size_t>(b.parent_body)];
    // Parent COM frame -> joint frame -> this COM frame, at q = 0.
    const Eigen::Isometry3d parent_com_to_joint = p.body_to_com.inverse() * b.parent_to_joint;
    const Eigen::Matrix3d r_parent_com_to_com =
        parent_com_to_joint.linear() * b.body_to_com.linear();
    const Eigen::Quaterniond rot_parent_to_this(r_parent_com_to_com.transpose());
    const Eigen::Vector3d axis_in_com = b.body_to_com.linear().transpose() * b.axis;
    const Eigen::Vector3d pivot_in_parent_com = parent_com_to_joint.translation();
    const Eigen::Vector3d pivot_to_com_in_com =
        b.body_to_com.linear().transpose() * b.body_to_com.translation();
    body->setupRevolute(i, b.mass_kg, bt(b.principal_inertia_kgm2), b.parent_body - 1,
                        btQuaternion(rot_parent_to_this.x(), rot_parent_to_this.y(),
                                     rot_parent_to_this.z(), rot_parent_to_this.w()),
                        bt(axis_in_com), bt(pivot_in_parent_com), bt(pivot_to_com_in_com), true);
    body->getLink(i).m_flags |= BT_MULTIBODYLINKFLAGS_DISABLE_ALL_PARENT_COLLISION;
    total_mass += b.mass_kg;
  }
  body->finalizeMultiDof();
  body->setLinearDamping(0.0);
  body->setAngularDamping(0.0);
  body->setUseGyroTerm(true);
  body->setCanSleep(false);
  body->setHasSelfCollision(true);
  world->addMultiBody(body.get());

  // Colliders, in each body's COM frame.
  for (std::size_t bi = 0; bi < art.bodies.size(); ++bi) {
    const SimBody& b = art.bodies[bi];
    if (b.shapes.empty()) continue;
    const int foot = static_cast<int>(bi) == feet[0].body   ? 0
                     : static_cast<int>(bi) == feet[1].body ? 1
                                                            : -1;
    const std::vector<CollisionShape> body_shapes =
        foot >= 0 ? foot_shapes(foot, b.shapes) : b.shapes;
    auto compound = std::make_unique<btCompoundShape>(false, static_cast<int>(body_shapes.size()));
    for (const auto& s : body_shapes) {
      std::unique_ptr<btCollisionShape> child;
      switch (s.kind) {
        case CollisionShape::Kind::kBox:
          child = std::make_unique<btBoxShape>(bt(s.box_size_m * 0.5));
          break;
        case CollisionShape::Kind::kSphere:
          child = std::make_unique<btSphereShape>(s.radius_m);
          break;
        case CollisionShape::Kind::kCylinder:
          child = std::make_unique<btCylinderShapeZ>(
              btVector3(s.radius_m, s.radius_m, s.length_m * 0.5));
          break;
        case CollisionShape::Kind::kCapsule:
          child = std::make_unique<btCapsuleShapeZ>(s.radius_m, s.length_m);
          break;
        case CollisionShape::Kind::kConvexHull: {
          auto hull = std::make_unique<btConvexHullShape>();
          for (const auto& pt : s.hull_points_m) hull->addPoint(bt(pt), false);
          hull->recalcLocalAabb();
          hull->optimizeConvexHull();
          child = std::move(hull);
          break;
        }
      }
      // Thin feet: Bullet's default 4 cm margin would float the robot on air.
      child->setMargin(0.001);
      compound->addChildShape(bt(b.body_to_com.inverse() * s.origin), child.get());
      shapes.push_back(std::move(child));
    }
    const int link = static_cast<int>(bi) - 1;
    auto collider = std::make_unique<btMultiBodyLinkCollider>(body.get(), link);
    collider->setCollisionShape(compound.get());
    // Bullet combines sliding coefficients by product, but rolling and spinning ones as
    // rolling_A·friction_B + friction_A·rolling_B: with 1 here and 0 on the floor, the robot's
    // friction 1 and the floor's rolling and spinning coefficients give exactly the floor's
    // numbers. A robot-side 1 would give every contact 0.8 m of rolling and spinning
    // resistance, which carries a standing foot's moments without any pressure moving.
    collider->setFriction(1.0);  // the floor's coefficient is the combined one
    collider->setRestitution(0.0);
    const double rolling = config.sole.contact == SoleContact::kLegacy ? 1.0 : 0.0;
    collider->setRollingFriction(rolling);
    collider->setSpinningFriction(rolling);
    world->addCollisionObject(collider.get(), btBroadphaseProxy::DefaultFilter,
                              btBroadphaseProxy::AllFilter);
    if (link < 0) {
      body->setBaseCollider(collider.get());
    } else {
      body->getLink(link).m_collider = collider.get();
    }
    shapes.push_back(std::move(compound));
    colliders.push_back(std::move(collider));
  }

  // Joint limits, servo parameters and the coupled HipYawPitch.
  for (const auto& info : joint_table()) {
    const Joint j = info.joint;
    const int b = art.body_of_joint[j];
    link_of_joint[j] = b - 1;
    if (b < 0) continue;
    auto limit = std::make_unique<btMultiBodyJointLimitConstraint>(body.get(), b - 1,
                                                                   info.lower_rad, info.upper_rad);
    world->addMultiBodyConstraint(limit.get());
    constraints.push_back(std::move(limit));

    const SimBody& moved = art.bodies[static_cast<std::size_t>(b)];
    servo[j] = servo_params(j, sc, moved.effective_inertia_kgm2, moved.link_inertia_kgm2,
                            servo_error.kp_factor[j], armature[j]);
  }
  if (art.mimic_follower_body > 0 && art.mimic_leader_body > 0) {
    auto gear = std::make_unique<CoupledHipConstraint>(
        body.get(), art.mimic_follower_body - 1, body.get(), art.mimic_leader_body - 1,
        btVector3(0, 0, 0), btVector3(0, 0, 0), btMatrix3x3::getIdentity(),
        btMatrix3x3::getIdentity());
    gear->setGearRatio(-1.0);  // q̇_R + ratio·q̇_L = 0
    gear->setErp(0.2);
    gear->setMaxAppliedImpulse(50.0);
    world->addMultiBodyConstraint(gear.get());
    constraints.push_back(std::move(gear));
  }

  // Frames the sensors and the ground truth need.
  const auto torso = art.locate("torso");
  torso_body = torso.first;
  torso_in_body = torso.second;
  if (model.find_link("ImuTorsoAccelerometer_frame")) {
    imu_in_torso = model.link_pose("ImuTorsoAccelerometer_frame").translation() -
                   model.link_pose("torso").translation();
  }
}

void SimRobot::Impl::locate_feet(const RobotModel& model) {
  for (int f = 0; f < 2; ++f) feet[static_cast<std::size_t>(f)] = locate_foot(art, model, f);
}

// A foot's collision shapes in its body frame (sole_geometry.hpp).
std::vector<CollisionShape> SimRobot::Impl::foot_shapes(
    int foot, const std::vector<CollisionShape>& shapes) const {
  return sole_shapes(config.sole, feet[static_cast<std::size_t>(foot)], shapes);
}

Eigen::Isometry3d SimRobot::Impl::body_world(int b) const {
  btTransform com;
  if (b == 0) {
    com = body->getBaseWorldTransform();
  } else {
    // From the current joint state, not a cache that only some of Bullet's paths refresh.
    com.setOrigin(body->localPosToWorld(b - 1, btVector3(0, 0, 0)));
    com.setBasis(body->localFrameToWorld(b - 1, btMatrix3x3::getIdentity()));
  }
  return eig(com) * art.bodies[static_cast<std::size_t>(b)].body_to_com.inverse();
}

double SimRobot::Impl::joint_position(Joint j) const {
  if (j == LHand || j == RHand) return last_written.position_rad[j];
  const int link = link_of_joint[j];
  if (link < 0) return 0.0;
  return body->getJointPos(link);
}

JointArray<double> SimRobot::Impl::joint_positions() const {
  JointArray<double> q{};
  for (const auto& info : joint_table()) q[info.joint] = joint_position(info.joint);
  return q;
}

void SimRobot::Impl::apply_servo_torques() {
  const double dt = config.physics_dt_s;
  for (const auto& info : joint_table()) {
    const Joint j = info.joint;
    const int link = link_of_joint[j];
    if (link < 0) continue;
    const double q = body->getJointPos(link);
    const double qd = body->getJointVel(link);
    const double tau = servo_torque(servo[j], active.position_rad[j], active.stiffness[j], q, qd,
                                    servo_error.encoder_offset_rad[j], servo_error.backlash_rad[j],
                                    drive[j], dt, j != RHipYawPitch);
    last_torque[j] = tau;
    body->addJointTorque(link, tau);
  }
}

void SimRobot::Impl::accumulate_fsr() {
  begin_step_contacts();
  // Each foot's ankle frame, found at its first manifold of this step: a pads sole touches the
  // floor in up to five manifolds (four pads and the sole box), and body_world walks the leg's
  // chain of frames each time. The same numbers as computing it per manifold, once.
  std::array<std::optional<Eigen::Isometry3d>, 2> world_to_ankle;
  const int manifolds = dispatcher->getNumManifolds();
  for (int m = 0; m < manifolds; ++m) {
    const btPersistentManifold* manifold = dispatcher->getManifoldByIndexInternal(m);
    const btCollisionObject* a = manifold->getBody0();
    const btCollisionObject* b = manifold->getBody1();
    const bool a_floor = floor->is_floor(a);
    const btCollisionObject* other = a_floor ? b : (floor->is_floor(b) ? a : nullptr);
    if (other == nullptr) continue;
    for (std::size_t f = 0; f < 2; ++f) {
      const int link = feet[f].body - 1;
      if (other != body->getLinkCollider(link)) continue;
      if (!world_to_ankle[f]) {
        world_to_ankle[f] = (body_world(feet[f].body) * feet[f].ankle_in_body).inverse();
      }
      for (int c = 0; c < manifold->getNumContacts(); ++c) {
        const btManifoldPoint& pt = manifold->getContactPoint(c);
        const double force_n = pt.getAppliedImpulse() / config.physics_dt_s;
        if (force_n <= 0) continue;
        const Eigen::Vector3d on_foot =
            eig(a_floor ? pt.getPositionWorldOnB() : pt.getPositionWorldOnA());
        add_contact(f, force_n, on_foot, *world_to_ankle[f] * on_foot);
      }
    }
  }
  end_step_contacts();
}

void SimRobot::Impl::step_cycle() {
  begin_cycle();
  const int n = substeps();
  for (int s = 0; s < n; ++s) {
    apply_servo_torques();
    if (pushes) {
      // Forces are cleared after every step: a push is applied again each step it lasts.
      const Eigen::Vector3d force_n = pushes->force_at(time_s + s * config.physics_dt_s);
      if (force_n.squaredNorm() > 0) body->addBaseForce(bt(force_n));
    }
    const auto t0 = std::chrono::steady_clock::now();
    world->stepSimulation(config.physics_dt_s, 0, config.physics_dt_s);
    engine_step_time += std::chrono::steady_clock::now() - t0;
    accumulate_fsr();
    ++steps;
  }
  time_s += config.control_dt_s;
}

SensorFrame SimRobot::Impl::sense() {
  const Eigen::Isometry3d torso = body_world(torso_body) * torso_in_body;
  const Eigen::Vector3d omega = eig(body->getBaseOmega());
  // Base velocity is at the base COM; move it to the IMU point.
  const Eigen::Vector3d base_com = eig(body->getBasePos());
  const Eigen::Vector3d imu_velocity =
      eig(body->getBaseVel()) + omega.cross(imu_world(torso) - base_com);
  return EngineNeutralNao::sense(joint_positions(), torso, omega, imu_velocity);
}

SimRobot::SimRobot(const RobotModel& model, const SimConfig& config)
    : impl_(std::make_unique<Impl>(model, config)) {
  reset_posture(standing_posture());
}

SimRobot::~SimRobot() = default;

JointArray<double> SimRobot::standing_posture() {
  JointArray<double> q{};
  q[LShoulderPitch] = q[RShoulderPitch] = 1.5;
  q[LShoulderRoll] = 0.15;
  q[RShoulderRoll] = -0.15;
  q[LElbowYaw] = -1.2;
  q[RElbowYaw] = 1.2;
  q[LElbowRoll] = -0.5;
  q[RElbowRoll] = 0.5;
  for (Joint side : {LHipPitch, RHipPitch}) q[side] = -0.4;
  for (Joint side : {LKneePitch, RKneePitch}) q[side] = 0.8;
  for (Joint side : {LAnklePitch, RAnklePitch}) q[side] = -0.4;
  return q;
}

void SimRobot::reset_posture(const JointArray<double>& posture_rad) {
  Impl& s = *impl_;
  const JointArray<double> q = s.rest_at(posture_rad);
  for (const auto& info : joint_table()) {
    const int link = s.link_of_joint[info.joint];
    if (link >= 0) {
      s.body->setJointPos(link, q[info.joint]);
      s.body->setJointVel(link, 0.0);
    }
  }
  // Place the base so that the sole with the least room touches the floor, torso upright above
  // the origin.
  s.body->setBaseWorldTransform(bt(s.art.bodies[0].body_to_com));
  s.body->setBaseVel(btVector3(0, 0, 0));
  s.body->setBaseOmega(btVector3(0, 0, 0));
  btAlignedObjectArray<btQuaternion> scratch_q;
  btAlignedObjectArray<btVector3> scratch_m;
  s.body->forwardKinematics(scratch_q, scratch_m);
  const Eigen::Vector3d torso0 = (s.body_world(s.torso_body) * s.torso_in_body).translation();
  const auto soles = s.sole_poses_world(s.foot_bodies_world());
  const double lift_m = EngineNeutralNao::lift_onto(
      *s.floor, torso0, {soles[0].translation(), soles[1].translation()});
  Eigen::Isometry3d base = s.art.bodies[0].body_to_com;
  base.pretranslate(Eigen::Vector3d(-torso0.x(), -torso0.y(), lift_m + 1e-4));
  s.body->setBaseWorldTransform(bt(base));
  s.body->forwardKinematics(scratch_q, scratch_m);
  s.body->updateCollisionObjectWorldTransforms(scratch_q, scratch_m);
}

SensorFrame SimRobot::read() {
  Impl& s = *impl_;
  if (s.started) s.step_cycle();
  SensorFrame f = s.sense();
  s.started = true;
  return f;
}

void SimRobot::write(const JointCommand& command) {
  impl_->queue(command);
}

double SimRobot::cycle_s() const {
  return impl_->config.control_dt_s;
}

GroundTruth SimRobot::ground_truth() const {
  const Impl& s = *impl_;
  const Eigen::Isometry3d torso = s.body_world(s.torso_body) * s.torso_in_body;
  GroundTruth g = s.ground_truth(torso, s.foot_bodies_world(), s.joint_positions());
  const Eigen::Vector3d omega = eig(s.body->getBaseOmega());
  g.torso_velocity_mps =
      eig(s.body->getBaseVel()) + omega.cross(torso.translation() - eig(s.body->getBasePos()));
  g.torso_angular_velocity_radps = omega;
  return g;
}

std::vector<BodyPose> SimRobot::body_poses() const {
  const Impl& s = *impl_;
  return link_poses(s.art, [&s](int b) { return s.body_world(b); });
}

double SimRobot::total_mass_kg() const {
  return impl_->total_mass;
}

std::array<FootContact, 2> SimRobot::foot_contacts() const {
  return impl_->foot_contacts();
}

std::array<Eigen::Vector3d, kFsrCount> SimRobot::fsr_world_m() const {
  return impl_->fsr_world_m(impl_->foot_bodies_world());
}

std::array<Eigen::Isometry3d, 2> SimRobot::sole_poses_world() const {
  return impl_->sole_poses_world(impl_->foot_bodies_world());
}

Eigen::Vector3d SimRobot::com_world_m() const {
  const Impl& s = *impl_;
  Eigen::Vector3d sum = s.art.bodies[0].mass_kg * eig(s.body->getBasePos());
  for (int l = 0; l < s.body->getNumLinks(); ++l) {
    sum += s.art.bodies[static_cast<std::size_t>(l + 1)].mass_kg *
           eig(s.body->localPosToWorld(l, btVector3(0, 0, 0)));
  }
  return sum / s.total_mass;
}

long SimRobot::physics_steps() const {
  return impl_->steps;
}

double SimRobot::engine_step_seconds() const {
  return std::chrono::duration<double>(impl_->engine_step_time).count();
}

double SimRobot::servo_torque_nm(Joint joint) const {
  return impl_->last_torque[joint];
}

std::uint64_t SimRobot::state_hash() const {
  const Impl& s = *impl_;
  Fnv1a h;
  auto mix = [&h](double v) { h.add(v); };
  const btTransform base = s.body->getBaseWorldTransform();
  for (int k = 0; k < 3; ++k) {
    mix(base.getOrigin()[k]);
    mix(s.body->getBaseVel()[k]);
    mix(s.body->getBaseOmega()[k]);
  }
  const btQuaternion q = base.getRotation();
  for (int k = 0; k < 4; ++k) mix(q[k]);
  for (int l = 0; l < s.body->getNumLinks(); ++l) {
    mix(s.body->getJointPos(l));
    mix(s.body->getJointVel(l));
  }
  return h.value();
}

}  // namespace gaitcoach::sim
