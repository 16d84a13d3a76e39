#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <vector>

#include "sim/friction_patches.hpp"
#include "sim/height_field.hpp"
#include "sim/sim_config.hpp"
#include "sim/uses.hpp"

class btCollisionObject;
class btCollisionShape;
class btCollisionWorld;
class btDispatcher;

namespace gaitcoach::sim {

// How far below the heightfield's lowest point the flat floor outside the uneven area lies, on
// both engines: more than any contact-breaking threshold (a few millimetres for the robot's
// links), so that inside the area it never makes contact points.
inline constexpr double kOuterFloorDropM = 0.01;

// What the robot stands on: the carpet as an infinite plane, or (uneven floor on) a Bullet
// heightfield over the floor area with a flat floor 1 cm below its lowest point outside it;
// with patch friction on, each contact point's friction set by the patch it lies in.
class Floor {
 public:
  // Draws the heightfield and the patches from their own streams of `seed`. Each contact
  // point gets the carpet's stiffness and damping over the sole's share of it that one of the
  // sole's points stands for. A flat floor is a large box in place of the plane when
  // `sole.contact` asks for it.
  Floor(const FloorConfig& carpet, const SoleConfig& sole, const UncertaintyConfig& uncertainty,
        std::uint64_t seed);

  // Per contact point: the carpet over the area one of a sole's points stands for.
  static double point_stiffness_npm(const FloorConfig& carpet, const SoleConfig& sole);
  static double point_damping_nspm(const FloorConfig& carpet, const SoleConfig& sole);
  ~Floor();
  Floor(const Floor&) = delete;
  Floor& operator=(const Floor&) = delete;

  void add_to(btCollisionWorld& world);
  void remove_from(btCollisionWorld& world);
  bool is_floor(const btCollisionObject* object) const;

  // The floor's height under a point, and the highest floor point under a rectangle.
  double height_m(double x_m, double y_m) const;
  double highest_m(double x_lo_m, double x_hi_m, double y_lo_m, double y_hi_m) const;
  // The friction factor of the patch under a point (1 without patches).
  double friction_factor(double x_m, double y_m) const;

  bool has_patches() const { return patches_.has_value(); }
  // Sets each floor contact's friction by its patch; call after collision detection and
  // before the solver, every physics step (Bullet resets it when it refreshes a contact).
  void apply_patch_friction(btDispatcher& dispatcher) const;

  const HeightField* height_field() const { return height_field_ ? &*height_field_ : nullptr; }
  const FrictionPatches* patches() const { return patches_ ? &*patches_ : nullptr; }

 private:
  std::optional<HeightField> height_field_;
  std::optional<FrictionPatches> patches_;
  std::vector<std::unique_ptr<btCollisionShape>> shapes_;
  std::vector<std::unique_ptr<btCollisionObject>> objects_;
};

}  // namespace gaitcoach::sim
