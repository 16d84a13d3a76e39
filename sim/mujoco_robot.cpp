#include "sim/mujoco_robot.hpp"

#include <mujoco/mujoco.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <functional>
#include <iomanip>
#include <mutex>
#include <random>
#include <sstream>
#include <stdexcept>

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
#include "sim/sim_robot.hpp"
#include "sim/sole_geometry.hpp"
#include "sim/torso_attitude.hpp"
#include "sim/uncertainty.hpp"
#include "sim/uses.hpp"

namespace gaitcoach::sim {
namespace {

const char* const kModelFile = "gaitcoach_nao.xml";
constexpr int kMaxContacts = 200;
constexpr int kMaxConstraintRows = 1000;

// MuJoCo's XML parser and compiler keep global state in 2.2: one model is compiled at a time.
std::mutex& loader_mutex() {
  static std::mutex m;
  return m;
}

std::string num(double v) {
  std::ostringstream s;
  s << std::setprecision(17) << v;
  return s.str();
}
std::string vec(const Eigen::Vector3d& v) {
  return num(v.x()) + " " + num(v.y()) + " " + num(v.z());
}
// MJCF quaternions are w x y z.
std::string quat(const Eigen::Matrix3d& r) {
  const Eigen::Quaterniond q(r);
  return num(q.w()) + " " + num(q.x()) + " " + num(q.y()) + " " + num(q.z());
}
std::string pose_attributes(const Eigen::Isometry3d& t) {
  return "pos=\"" + vec(t.translation()) + "\" quat=\"" + quat(t.linear()) + "\"";
}

Eigen::Isometry3d body_pose(const mjData* d, int id) {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) t.linear()(r, c) = d->xmat[9 * id + 3 * r + c];
    t.translation()[r] = d->xpos[3 * id + r];
  }
  return t;
}

}  // namespace

struct MujocoRobot::Impl : EngineNeutralNao {
  // The bodies as Bullet has them (the armature in each child's inertia), for the frames and
  // the servo gains; and the same bodies without the armature, for MuJoCo's inertias, which
  // take the armature on the joint instead (a rigid body's inertia must satisfy A + B >= C, and
  // a light link plus a rotor's reflected inertia about one axis does not).
  Articulation art;
  Articulation bare;
  JointArray<double> armature{};
  std::unique_ptr<Floor> floor;  // the same heights and patches as Bullet's, from the same seed
  std::string xml;
  mjModel* m = nullptr;
  mjData* d = nullptr;

  // MuJoCo ids per articulation body; qpos and dof addresses per Nao joint (-1: not simulated).
  std::vector<int> body_id;
  JointArray<int> qpos_of_joint{};
  JointArray<int> dof_of_joint{};
  std::vector<int> floor_geoms;

  Impl(const RobotModel& model, const SimConfig& cfg);
  ~Impl();
  Impl(const Impl&) = delete;
  Impl& operator=(const Impl&) = delete;
  std::string write_mjcf() const;
  void compile();
  void apply_servo_torques();
  void physics_step();
  void accumulate_fsr();
  void step_cycle();
  SensorFrame sense();
  Eigen::Isometry3d body_world(int b) const {
    return body_pose(d, body_id[static_cast<std::size_t>(b)]);
  }
  std::array<Eigen::Isometry3d, 2> foot_bodies_world() const {
    return {body_world(feet[0].body), body_world(feet[1].body)};
  }
  double joint_position(Joint j) const {
    if (j == LHand || j == RHand) return last_written.position_rad[j];
    return qpos_of_joint[j] < 0 ? 0.0 : d->qpos[qpos_of_joint[j]];
  }
  JointArray<double> joint_positions() const {
    JointArray<double> q{};
    for (const auto& info : joint_table()) q[info.joint] = joint_position(info.joint);
    return q;
  }
};

MujocoRobot::Impl::Impl(const RobotModel& model, const SimConfig& cfg) : EngineNeutralNao(cfg) {
  const UncertaintyConfig& u = config.uncertainty;
  armature = servo_armature(config.servo);
  {
    auto mass_rng = source_stream(config.seed, "mass");
    const RobotModel perturbed =
        u.factor(u.mass) > 0 ? perturb_masses(model, u.mass, u.factor(u.mass), mass_rng) : model;
    art = build_articulation(perturbed, armature);
    bare = build_articulation(perturbed, JointArray<double>{});
  }
  for (const auto& info : joint_table()) {
    if (info.joint == RHipYawPitch || info.joint == LHand || info.joint == RHand) continue;
    if (art.body_of_joint[info.joint] < 0) {
      throw InputError(model.source + ": the model lacks the Nao joint '" + std::string(info.name) +
                       "' that the simulation drives");
    }
  }
  for (int f = 0; f < 2; ++f) feet[static_cast<std::size_t>(f)] = locate_foot(art, model, f);
  floor = std::make_unique<Floor>(config.floor, config.sole, config.uncertainty, config.seed);
  xml = write_mjcf();
  compile();

  for (const auto& info : joint_table()) {
    const Joint j = info.joint;
    const int b = art.body_of_joint[j];
    if (b < 0) continue;
    const SimBody& moved = art.bodies[static_cast<std::size_t>(b)];
    servo[j] = servo_params(j, config.servo, moved.effective_inertia_kgm2, moved.link_inertia_kgm2,
                            servo_error.kp_factor[j], armature[j]);
  }
  const auto torso = art.locate("torso");
  torso_body = torso.first;
  torso_in_body = torso.second;
  if (model.find_link("ImuTorsoAccelerometer_frame")) {
    imu_in_torso = model.link_pose("ImuTorsoAccelerometer_frame").translation() -
                   model.link_pose("torso").translation();
  }
}

MujocoRobot::Impl::~Impl() {
  if (d) mj_deleteData(d);
  if (m) mj_deleteModel(m);
}

// The articulation as MJCF. Each body's frame is its owner link's frame; its inertial frame is
// the articulation's principal COM frame, so MuJoCo gets exactly the masses and inertias Bullet
// gets. The carpet is a plane of the highest priority, so that its friction, condim and solref
// are the contact's whatever the robot's geoms say.
std::string MujocoRobot::Impl::write_mjcf() const {
  const FloorConfig& carpet = config.floor;
  const HeightField* hf = floor->height_field();
  std::ostringstream x;
  x << "<mujoco model=\"gaitcoach_nao\">\n"
    << "  <compiler angle=\"radian\" inertiafromgeom=\"false\" balanceinertia=\"false\"/>\n"
    << "  <option timestep=\"" << num(config.physics_dt_s) << "\" gravity=\"0 0 " << num(-kGravity)
    << "\" integrator=\"Euler\"/>\n"
    // MuJoCo 2.2 allocates its constraint buffers (dense njmax x njmax among them) up front:
    // 3000 rows cost 0.6 s per trial to allocate. 200 contacts and 1000 rows are several times
    // what a walk on the uneven floor uses; a step that runs out is refused (step_cycle).
    << "  <size njmax=\"" << kMaxConstraintRows << "\" nconmax=\"" << kMaxContacts << "\"/>\n";
  x << "  <asset>\n";
  if (hf) {
    const double rx = 0.5 * (hf->x_max_m() - hf->x0_m());
    const double ry = 0.5 * (hf->y_max_m() - hf->y0_m());
    const double top = std::max(hf->max_m() - hf->min_m(), 1e-6);
    x << "    <hfield name=\"uneven\" nrow=\"" << hf->rows() << "\" ncol=\"" << hf->columns()
      << "\" size=\"" << num(rx) << " " << num(ry) << " " << num(top) << " 0.005\"/>\n";
  }
  int mesh_count = 0;
  for (const auto& b : art.bodies) {
    for (const auto& s : b.shapes) {
      if (s.kind != CollisionShape::Kind::kConvexHull) continue;
      x << "    <mesh name=\"hull" << mesh_count++ << "\" vertex=\"";
      for (const auto& p : s.hull_points_m) x << vec(p) << " ";
      x << "\"/>\n";
    }
  }
  x << "  </asset>\n  <worldbody>\n";
  // The carpet: Bullet's per-point k and d cannot be given to MuJoCo's contacts, which are
  // soft constraints; the time constant d/k and critical damping are (docs/simulation.md).
  const double timeconst =
      std::max(carpet.damping_nspm_per_m2 / carpet.stiffness_npm_per_m2, 2.0 * config.physics_dt_s);
  const std::string floor_attrs = "priority=\"1\" condim=\"4\" friction=\"" + num(carpet.friction) +
                                  " " + num(carpet.spinning_friction) + " " +
                                  num(carpet.rolling_friction) + "\" solref=\"" + num(timeconst) +
                                  " 1\"";
  if (hf) {
    const Eigen::Vector3d centre(0.5 * (hf->x0_m() + hf->x_max_m()),
                                 0.5 * (hf->y0_m() + hf->y_max_m()), hf->min_m());
    x << "    <geom name=\"floor_uneven\" type=\"hfield\" hfield=\"uneven\" pos=\"" << vec(centre)
      << "\" " << floor_attrs << "/>\n";
    x << "    <geom name=\"floor\" type=\"plane\" size=\"0 0 1\" pos=\"0 0 "
      << num(hf->min_m() - kOuterFloorDropM) << "\" " << floor_attrs << "/>\n";
  } else {
    x << "    <geom name=\"floor\" type=\"plane\" size=\"0 0 1\" " << floor_attrs << "/>\n";
  }

  // Children of each body, to nest them.
  std::vector<std::vector<std::size_t>> children(art.bodies.size());
  for (std::size_t b = 1; b < art.bodies.size(); ++b) {
    children[static_cast<std::size_t>(art.bodies[b].parent_body)].push_back(b);
  }
  std::vector<int> joint_of_body(art.bodies.size(), -1);
  for (const auto& info : joint_table()) {
    const int b = art.body_of_joint[info.joint];
    if (b >= 0) joint_of_body[static_cast<std::size_t>(b)] = static_cast<int>(info.joint);
  }
  int hull_index = 0;
  std::function<void(std::size_t, int)> emit = [&](std::size_t bi, int depth) {
    const SimBody& b = art.bodies[bi];
    const std::string pad(static_cast<std::size_t>(2 * depth + 4), ' ');
    const Eigen::Isometry3d frame = bi == 0 ? Eigen::Isometry3d::Identity() : b.parent_to_joint;
    x << pad << "<body name=\"b" << bi << "\" " << pose_attributes(frame) << ">\n";
    if (bi == 0) {
      x << pad << "  <freejoint name=\"base\"/>\n";
    } else {
      const int jn = joint_of_body[bi];
      x << pad << "  <joint name=\"j" << bi << "\" type=\"hinge\" axis=\"" << vec(b.axis) << "\"";
      if (jn >= 0) {
        const JointInfo& info = joint_table()[static_cast<std::size_t>(jn)];
        x << " limited=\"true\" range=\"" << num(info.lower_rad) << " " << num(info.upper_rad)
          << "\" armature=\"" << num(armature[static_cast<std::size_t>(jn)]) << "\"";
      }
      x << "/>\n";
    }
    const SimBody& inertial = bare.bodies[bi];
    x << pad << "  <inertial " << pose_attributes(inertial.body_to_com) << " mass=\""
      << num(inertial.mass_kg) << "\" diaginertia=\"" << vec(inertial.principal_inertia_kgm2)
      << "\"/>\n";
    int foot = -1;
    for (int f = 0; f < 2; ++f) {
      if (feet[static_cast<std::size_t>(f)].body == static_cast<int>(bi)) foot = f;
    }
    const std::vector<CollisionShape> shapes =
        foot >= 0 ? sole_shapes(config.sole, feet[static_cast<std::size_t>(foot)], b.shapes)
                  : b.shapes;
    for (const auto& s : shapes) {
      // Group 1: the robot; the floor is group 0 (floor_height_m() looks at group 0 only).
      x << pad << "  <geom " << pose_attributes(s.origin) << " group=\"1\" friction=\"1 0 0\" ";
      switch (s.kind) {
        case CollisionShape::Kind::kBox:
          x << "type=\"box\" size=\"" << vec(0.5 * s.box_size_m) << "\"";
          break;
        case CollisionShape::Kind::kSphere:
          x << "type=\"sphere\" size=\"" << num(s.radius_m) << "\"";
          break;
        case CollisionShape::Kind::kCylinder:
          x << "type=\"cylinder\" size=\"" << num(s.radius_m) << " " << num(0.5 * s.length_m)
            << "\"";
          break;
        case CollisionShape::Kind::kCapsule:
          x << "type=\"capsule\" size=\"" << num(s.radius_m) << " " << num(0.5 * s.length_m)
            << "\"";
          break;
        case CollisionShape::Kind::kConvexHull:
          x << "type=\"mesh\" mesh=\"hull" << hull_index++ << "\"";
          break;
      }
      x << "/>\n";
    }
    for (std::size_t c : children[bi]) emit(c, depth + 1);
    x << pad << "</body>\n";
  };
  emit(0, 0);
  x << "  </worldbody>\n";

  // Bullet's robot never collides with its own ancestors (not only the direct parent, which is
  // MuJoCo's default): the same pairs are excluded here.
  x << "  <contact>\n";
  for (std::size_t b = 1; b < art.bodies.size(); ++b) {
    int p = art.bodies[static_cast<std::size_t>(art.bodies[b].parent_body)].parent_body;
    for (; p >= 0; p = art.bodies[static_cast<std::size_t>(p)].parent_body) {
      x << "    <exclude body1=\"b" << p << "\" body2=\"b" << b << "\"/>\n";
    }
  }
  x << "  </contact>\n";
  if (art.mimic_follower_body > 0 && art.mimic_leader_body > 0) {
    x << "  <equality>\n    <joint joint1=\"j" << art.mimic_follower_body << "\" joint2=\"j"
      << art.mimic_leader_body << "\" polycoef=\"0 1 0 0 0\"/>\n  </equality>\n";
  }
  x << "</mujoco>\n";
  return x.str();
}

void MujocoRobot::Impl::compile() {
  {
    std::lock_guard<std::mutex> lock(loader_mutex());
    auto vfs = std::make_unique<mjVFS>();
    mj_defaultVFS(vfs.get());
    const int size = static_cast<int>(xml.size());
    if (mj_makeEmptyFileVFS(vfs.get(), kModelFile, size) != 0) {
      throw InputError("mujoco: cannot make the in-memory model file");
    }
    const int index = mj_findFileVFS(vfs.get(), kModelFile);
    std::memcpy(vfs->filedata[index], xml.data(), xml.size());
    char error[1000] = "";
    m = mj_loadXML(kModelFile, vfs.get(), error, sizeof error);
    mj_deleteVFS(vfs.get());
    if (m == nullptr) throw InputError(std::string("mujoco: the generated model: ") + error);
  }
  if (const HeightField* hf = floor->height_field()) {
    // MuJoCo's elevations are 0..1 of the field's top, row-major from −y, x fastest: the
    // HeightField's own layout.
    const double span = std::max(hf->max_m() - hf->min_m(), 1e-6);
    const int adr = m->hfield_adr[0];
    for (int r = 0; r < hf->rows(); ++r) {
      for (int c = 0; c < hf->columns(); ++c) {
        m->hfield_data[adr + r * hf->columns() + c] =
            static_cast<float>((hf->at(c, r) - hf->min_m()) / span);
      }
    }
  }
  d = mj_makeData(m);
  body_id.resize(art.bodies.size());
  for (std::size_t b = 0; b < art.bodies.size(); ++b) {
    body_id[b] = mj_name2id(m, mjOBJ_BODY, ("b" + std::to_string(b)).c_str());
  }
  qpos_of_joint.fill(-1);
  dof_of_joint.fill(-1);
  for (const auto& info : joint_table()) {
    const int b = art.body_of_joint[info.joint];
    if (b < 0) continue;
    const int jid = mj_name2id(m, mjOBJ_JOINT, ("j" + std::to_string(b)).c_str());
    qpos_of_joint[info.joint] = m->jnt_qposadr[jid];
    dof_of_joint[info.joint] = m->jnt_dofadr[jid];
  }
  for (const char* name : {"floor", "floor_uneven"}) {
    const int g = mj_name2id(m, mjOBJ_GEOM, name);
    if (g >= 0) floor_geoms.push_back(g);
  }
  total_mass = 0.0;
  for (int b = 1; b < m->nbody; ++b) total_mass += m->body_mass[b];
}

void MujocoRobot::Impl::apply_servo_torques() {
  const double dt = config.physics_dt_s;
  for (const auto& info : joint_table()) {
    const Joint j = info.joint;
    const int dof = dof_of_joint[j];
    if (dof < 0) continue;
    const double tau =
        servo_torque(servo[j], active.position_rad[j], active.stiffness[j],
                     d->qpos[qpos_of_joint[j]], d->qvel[dof], servo_error.encoder_offset_rad[j],
                     servo_error.backlash_rad[j], drive[j], dt, j != RHipYawPitch);
    d->qfrc_applied[dof] = tau;
    last_torque[j] = tau;
  }
}

// One physics step. With friction patches the position stage is run by hand so that each
// floor contact's friction can be set by the patch under it between collision detection and
// the building of the constraints (MuJoCo 2.2 has no hook there), as Bullet's world does.
void MujocoRobot::Impl::physics_step() {
  if (!floor->has_patches()) {
    mj_step(m, d);
    return;
  }
  mj_checkPos(m, d);
  mj_checkVel(m, d);
  mj_kinematics(m, d);
  mj_comPos(m, d);
  mj_camlight(m, d);
  mj_tendon(m, d);
  mj_crb(m, d);
  mj_factorM(m, d);
  mj_collision(m, d);
  for (int i = 0; i < d->ncon; ++i) {
    mjContact& c = d->contact[i];
    if (std::find(floor_geoms.begin(), floor_geoms.end(), c.geom1) == floor_geoms.end() &&
        std::find(floor_geoms.begin(), floor_geoms.end(), c.geom2) == floor_geoms.end()) {
      continue;
    }
    const double f = floor->friction_factor(c.pos[0], c.pos[1]);
    for (int k = 0; k < 5; ++k) c.friction[k] *= f;
  }
  mj_makeConstraint(m, d);
  mj_transmission(m, d);
  mj_projectConstraint(m, d);
  mj_forwardSkip(m, d, mjSTAGE_POS, 0);
  mj_checkAcc(m, d);
  mj_Euler(m, d);
}

// After a step, the contacts, their forces and the bodies' poses all belong to the state the
// step started from: the FSRs read them together.
void MujocoRobot::Impl::accumulate_fsr() {
  begin_step_contacts();
  std::array<Eigen::Isometry3d, 2> world_to_ankle;
  for (std::size_t f = 0; f < 2; ++f) {
    world_to_ankle[f] = (body_world(feet[f].body) * feet[f].ankle_in_body).inverse();
  }
  for (int i = 0; i < d->ncon; ++i) {
    const mjContact& c = d->contact[i];
    const bool floor1 =
        std::find(floor_geoms.begin(), floor_geoms.end(), c.geom1) != floor_geoms.end();
    const bool floor2 =
        std::find(floor_geoms.begin(), floor_geoms.end(), c.geom2) != floor_geoms.end();
    if (floor1 == floor2) continue;
    const int other_body = m->geom_bodyid[floor1 ? c.geom2 : c.geom1];
    for (std::size_t f = 0; f < 2; ++f) {
      if (other_body != body_id[static_cast<std::size_t>(feet[f].body)]) continue;
      mjtNum force[6];
      mj_contactForce(m, d, i, force);
      const double force_n = force[0];
      if (force_n <= 0) continue;
      const Eigen::Vector3d p(c.pos[0], c.pos[1], c.pos[2]);
      add_contact(f, force_n, p, world_to_ankle[f] * p);
    }
  }
  end_step_contacts();
}

void MujocoRobot::Impl::step_cycle() {
  begin_cycle();
  const int base = body_id[0];
  const int n = substeps();
  for (int s = 0; s < n; ++s) {
    apply_servo_torques();
    if (pushes) {
      // xfrc_applied acts at the body's centre of mass, as Bullet's base force does.
      const Eigen::Vector3d force_n = pushes->force_at(time_s + s * config.physics_dt_s);
      for (int k = 0; k < 3; ++k) d->xfrc_applied[6 * base + k] = force_n[k];
    }
    const auto t0 = std::chrono::steady_clock::now();
    physics_step();
    engine_step_time += std::chrono::steady_clock::now() - t0;
    if (d->warning[mjWARN_CONTACTFULL].number > 0 || d->warning[mjWARN_CNSTRFULL].number > 0) {
      throw std::runtime_error("mujoco: more than " + std::to_string(kMaxContacts) +
                               " contacts or " + std::to_string(kMaxConstraintRows) +
                               " constraint rows in one step; the step would drop contacts");
    }
    accumulate_fsr();
    ++steps;
  }
  time_s += config.control_dt_s;
  // The step leaves the poses of the state it started from: bring them to the new state.
  mj_kinematics(m, d);
}

SensorFrame MujocoRobot::Impl::sense() {
  const Eigen::Isometry3d base = body_world(0);
  const Eigen::Isometry3d torso = body_world(torso_body) * torso_in_body;
  // The free joint's velocity: the body origin's, in the world, and the angular velocity in the
  // body's own frame.
  const Eigen::Vector3d omega = base.linear() * Eigen::Vector3d(d->qvel[3], d->qvel[4], d->qvel[5]);
  const Eigen::Vector3d v_origin(d->qvel[0], d->qvel[1], d->qvel[2]);
  const Eigen::Vector3d imu_velocity =
      v_origin + omega.cross(imu_world(torso) - base.translation());
  return EngineNeutralNao::sense(joint_positions(), torso, omega, imu_velocity);
}

MujocoRobot::MujocoRobot(const RobotModel& model, const SimConfig& config)
    : impl_(std::make_unique<Impl>(model, config)) {
  MujocoRobot::reset_posture(SimRobot::standing_posture());
}

MujocoRobot::~MujocoRobot() = default;

void MujocoRobot::reset_posture(const JointArray<double>& posture_rad) {
  Impl& s = *impl_;
  mj_resetData(s.m, s.d);
  const JointArray<double> q = s.rest_at(posture_rad);
  for (const auto& info : joint_table()) {
    if (s.qpos_of_joint[info.joint] >= 0) s.d->qpos[s.qpos_of_joint[info.joint]] = q[info.joint];
  }
  // As SimRobot: the sole with the least room touches the floor, torso upright above the
  // origin. The free joint's position is the base body's origin.
  const int qb = s.m->jnt_qposadr[0];
  for (int k = 0; k < 7; ++k) s.d->qpos[qb + k] = k == 3 ? 1.0 : 0.0;
  mj_kinematics(s.m, s.d);
  const Eigen::Vector3d torso0 = (s.body_world(s.torso_body) * s.torso_in_body).translation();
  const auto soles = s.sole_poses_world(s.foot_bodies_world());
  const double lift_m = EngineNeutralNao::lift_onto(
      *s.floor, torso0, {soles[0].translation(), soles[1].translation()});
  s.d->qpos[qb + 0] = -torso0.x();
  s.d->qpos[qb + 1] = -torso0.y();
  s.d->qpos[qb + 2] = lift_m + 1e-4;
  mj_forward(s.m, s.d);
}

SensorFrame MujocoRobot::read() {
  Impl& s = *impl_;
  if (s.started) s.step_cycle();
  SensorFrame f = s.sense();
  s.started = true;
  return f;
}

void MujocoRobot::write(const JointCommand& command) {
  impl_->queue(command);
}

double MujocoRobot::cycle_s() const {
  return impl_->config.control_dt_s;
}

GroundTruth MujocoRobot::ground_truth() const {
  const Impl& s = *impl_;
  const Eigen::Isometry3d base = s.body_world(0);
  const Eigen::Isometry3d torso = s.body_world(s.torso_body) * s.torso_in_body;
  GroundTruth g = s.ground_truth(torso, s.foot_bodies_world(), s.joint_positions());
  const Eigen::Vector3d omega =
      base.linear() * Eigen::Vector3d(s.d->qvel[3], s.d->qvel[4], s.d->qvel[5]);
  g.torso_velocity_mps = Eigen::Vector3d(s.d->qvel[0], s.d->qvel[1], s.d->qvel[2]) +
                         omega.cross(torso.translation() - base.translation());
  g.torso_angular_velocity_radps = omega;
  return g;
}

std::vector<BodyPose> MujocoRobot::body_poses() const {
  const Impl& s = *impl_;
  return link_poses(s.art, [&s](int b) { return s.body_world(b); });
}

double MujocoRobot::total_mass_kg() const {
  return impl_->total_mass;
}

std::array<FootContact, 2> MujocoRobot::foot_contacts() const {
  return impl_->foot_contacts();
}

std::array<Eigen::Vector3d, kFsrCount> MujocoRobot::fsr_world_m() const {
  return impl_->fsr_world_m(impl_->foot_bodies_world());
}

std::array<Eigen::Isometry3d, 2> MujocoRobot::sole_poses_world() const {
  return impl_->sole_poses_world(impl_->foot_bodies_world());
}

Eigen::Vector3d MujocoRobot::com_world_m() const {
  const Impl& s = *impl_;
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  for (int b = 1; b < s.m->nbody; ++b) {
    sum += s.m->body_mass[b] *
           Eigen::Vector3d(s.d->xipos[3 * b], s.d->xipos[3 * b + 1], s.d->xipos[3 * b + 2]);
  }
  return sum / s.total_mass;
}

long MujocoRobot::physics_steps() const {
  return impl_->steps;
}

double MujocoRobot::engine_step_seconds() const {
  return std::chrono::duration<double>(impl_->engine_step_time).count();
}

std::uint64_t MujocoRobot::state_hash() const {
  const Impl& s = *impl_;
  Fnv1a h;
  for (int k = 0; k < s.m->nq; ++k) h.add(s.d->qpos[k]);
  for (int k = 0; k < s.m->nv; ++k) h.add(s.d->qvel[k]);
  return h.value();
}

double MujocoRobot::floor_height_m(double x_m, double y_m) const {
  const Impl& s = *impl_;
  const mjtNum from[3] = {x_m, y_m, 1.0};
  const mjtNum down[3] = {0.0, 0.0, -1.0};
  const mjtByte floor_only[mjNGROUP] = {1, 0, 0, 0, 0, 0};
  int geom = -1;
  const mjtNum distance = mj_ray(s.m, s.d, from, down, floor_only, 1, -1, &geom);
  return distance < 0 ? std::nan("") : 1.0 - distance;
}

const std::string& MujocoRobot::mjcf() const {
  return impl_->xml;
}

double MujocoRobot::servo_torque_nm(Joint joint) const {
  return impl_->last_torque[joint];
}

}  // namespace gaitcoach::sim
