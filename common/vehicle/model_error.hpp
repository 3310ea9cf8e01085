#pragma once
// How far the controllers' nominal model is from the truth (the vehicle file the simulator
// integrates): the axis of model error along which the adaptive law of eq. 30-31 is put to work.
//
// The nominal vehicle is the true one with
//   mass m and yaw inertia I_z                      x mass        x draw(random.mass)
//   every acceleration derivative X'_udot..N'_rdot  x added_mass  x draw(random.added_mass)
//   the velocity derivatives of equation d (X Y Z N) x damping[d] x draw(random.damping), one draw per d
// where draw(b) is uniform in [1 - b, 1 + b], drawn from the run's seed (Scenario::SeedStream::
// model_error), so seed k of a batch is one model-error draw and runs paired by seed share it.
//
// The default (kDefault*) is the error a vehicle like this one is modelled with: the mass is weighed
// (5 %), the added mass comes from strip theory or model tests (30 %), the damping from captive-model
// tests and empirical formulas (50 %). `model_error: exact` is the true model (the exact-model variant).
#include <cstdint>

#include "core/config.hpp"
#include "core/types.hpp"
#include "vehicle/hydrodynamics.hpp"

namespace hov::vehicle {

inline constexpr double kDefaultMassError = 0.05;
inline constexpr double kDefaultAddedMassError = 0.3;
inline constexpr double kDefaultDampingError = 0.5;
/// Largest random half-width: a factor must stay positive (1 - b > 0).
inline constexpr double kMaxRandomModelError = 0.9;
/// Range of a stated factor (beyond, the nominal model is not the vehicle's).
inline constexpr double kMinModelFactor = 0.1, kMaxModelFactor = 10.0;

struct ModelError {
  double mass = 1.0;
  double added_mass = 1.0;
  Vec4 damping = Vec4::Ones();  ///< X Y Z N equations
  double random_mass = kDefaultMassError;
  double random_added_mass = kDefaultAddedMassError;
  double random_damping = kDefaultDampingError;

  static ModelError exact_model() {
    ModelError e;
    e.random_mass = e.random_added_mass = e.random_damping = 0.0;
    return e;
  }
  /// No factor differs from 1 and nothing is drawn.
  bool exact() const;
  /// A random draw is part of the error (the seed changes the nominal model).
  bool random() const { return random_mass > 0.0 || random_added_mass > 0.0 || random_damping > 0.0; }
  /// The factors of one run: the stated ones times the draws of `seed`.
  struct Factors {
    double mass = 1.0, added_mass = 1.0;
    Vec4 damping = Vec4::Ones();
  };
  Factors factors(std::uint64_t seed) const;
  /// The nominal vehicle for `truth` and the run seeded `seed`.
  VehicleParams apply(const VehicleParams& truth, std::uint64_t seed) const;

  /// `exact`, or a mapping {mass, added_mass, damping: [X Y Z N], random: {mass, added_mass,
  /// damping}}; missing keys keep the defaults above. Range errors name file, key and line.
  static ModelError from_yaml(const ConfigNode& node);
};

}  // namespace hov::vehicle
