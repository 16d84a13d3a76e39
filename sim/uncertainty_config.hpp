#pragma once

#include "sim/uses.hpp"

namespace gaitcoach::sim {

// The uncertainty model: what makes the simulated world differ from the commands, drawn per
// trial from SimConfig::seed. docs/uncertainty.md gives every number and why. Each source has
// its own random stream (sim/random_streams.hpp), so switching one on or off, or adding a new
// one, leaves the others' draws as they were.
//
// Every source has `enabled` and `scale`; a source's magnitudes (the parameters marked
// "scaled") are multiplied by its own scale and by UncertaintyConfig::scale. Rates, durations,
// lengths and areas are not scaled.

// 1. Servo calibration error, gear play and gain scatter, per joint.
struct ServoErrorConfig {
  bool enabled = true;
  double scale = 1.0;
  // Calibration: the encoder's zero is off by N(0, σ) (clipped at 3σ): the servo holds the
  // joint there while reporting the command. 0.25°, a calibrated robot's (an estimate). Scaled.
  double offset_sigma_rad = 0.0044;
  // Gear play: the joint moves freely within ±b of the motor's position, b drawn per joint
  // uniformly in [b/2, b]: a play 2b of 0.7° to 1.4°, B-Human's "good robot". Scaled.
  double backlash_rad = 0.012;
  // Position gain scatter: kp × (1 + U(−s, s)); kd keeps the damping ratio. Scaled.
  double kp_scatter = 0.05;
};

// 2. Sensor noise and per-trial bias. The sigmas are SimConfig::noise; this switches and
// scales them (white noise and bias alike).
struct SensorNoiseUncertainty {
  bool enabled = true;
  double scale = 1.0;
};

// The floor area that patches and unevenness cover: the walking course and some margin.
struct FloorAreaConfig {
  double x_min_m = -1.0;
  double x_max_m = 13.0;
  double half_width_m = 1.5;  // y from −half_width to +half_width
};

// 3. Carpet friction by patch: square patches over the area, each with the nominal friction
// × (1 + U(−v, v)); outside the area the nominal carpet.
struct PatchFrictionConfig {
  bool enabled = true;
  double scale = 1.0;
  double patch_m = 0.5;
  double variation = 0.10;  // scaled
};

// 4. Millimetre-scale unevenness: a smooth random height field over the area (a Bullet
// heightfield in place of the plane), Gaussian-correlated, normalised so that its largest
// |height| is the amplitude. Outside the area a flat floor 1 cm below the field's lowest point.
struct UnevenFloorConfig {
  bool enabled = true;
  double scale = 1.0;
  double amplitude_m = 0.002;         // scaled
  double correlation_length_m = 0.2;  // distance at which the correlation falls to 1/e
  double grid_m = 0.05;               // heightfield sample spacing
};

// 5. Mass and centre-of-mass errors per model link, applied before links are merged.
struct MassErrorConfig {
  bool enabled = true;
  double scale = 1.0;
  double mass_fraction = 0.05;  // mass and inertia × (1 + U(−f, f)); scaled
  double com_offset_m = 0.005;  // each COM coordinate + U(−d, d); scaled
};

// 6. Occasional small pushes on the torso: horizontal, random direction, magnitude uniform in
// [force/2, force], gaps between pushes exponential with the given mean (Poisson arrivals).
struct PushConfig {
  bool enabled = true;
  double scale = 1.0;
  double mean_interval_s = 15.0;
  double duration_s = 0.1;
  double force_n = 3.0;  // scaled
};

struct UncertaintyConfig {
  double scale = 1.0;  // multiplies every source's magnitudes
  ServoErrorConfig servo;
  SensorNoiseUncertainty sensor_noise;
  FloorAreaConfig area;
  PatchFrictionConfig friction_patches;
  UnevenFloorConfig floor;
  MassErrorConfig mass;
  PushConfig pushes;

  // The calibrated defaults, `--uncertainty default`: every source on, at the Nao's magnitudes
  // where they are published and at stated estimates elsewhere (docs/uncertainty.md).
  static UncertaintyConfig defaults() { return {}; }
  // A perfect world: every source off, the sensor noise too: `--uncertainty none`.
  static UncertaintyConfig none() {
    UncertaintyConfig c;
    c.servo.enabled = c.sensor_noise.enabled = c.friction_patches.enabled = c.floor.enabled =
        c.mass.enabled = c.pushes.enabled = false;
    return c;
  }
  // Sensor noise only: the simulator as it was before the uncertainty model, and what a
  // SimConfig built in code gets, so that tests written against the ideal world keep it.
  static UncertaintyConfig sensors_only() {
    UncertaintyConfig c = none();
    c.sensor_noise.enabled = true;
    return c;
  }

  // A source's effective magnitude multiplier (0 when it is off).
  template <typename Source>
  double factor(const Source& source) const {
    return source.enabled ? scale * source.scale : 0.0;
  }
};

}  // namespace gaitcoach::sim
