#pragma once
// A scenario file: vehicle, current, reference, faults with times, controller and allocator choice,
// seed and duration. See deploy/scenarios/*.yaml and docs/SCENARIOS.md for the keys.
#include <filesystem>
#include <string>
#include <vector>

#include "allocation/allocator.hpp"
#include "allocation/thruster_geometry.hpp"
#include "core/config.hpp"
#include "dynamics/adaptive_controller.hpp"
#include "environment/ocean_current.hpp"
#include "fdi/thruster_diagnosis.hpp"
#include "kinematics/kinematics_controller.hpp"
#include "nmpc/nmpc_controller.hpp"
#include "observer/current_observer.hpp"
#include "reference/path_governor.hpp"
#include "reference/reference.hpp"
#include "vehicle/hydrodynamics.hpp"
#include "vehicle/model_error.hpp"
#include "vehicle/vehicle_simulator.hpp"

namespace hov::sim {

struct FaultEvent {
  double time = 0.0;               ///< s
  std::vector<double> efficiency;  ///< per thruster, 0..1 (1 healthy, 0 failed)
  bool reported = true;            ///< false: applied by the vehicle only (a silent fault)
};

struct TimeWindow {
  double start = 0.0, end = 0.0;
};

/// Physical bounds on what a scenario file may say (checked by Scenario::from_yaml with the
/// file/key/line error).
inline constexpr double kMaxDistance = 1.2e4;       ///< m: positions (the deepest ocean is 11 km)
inline constexpr double kMaxSpeed = 3.0;            ///< m/s: vehicle and current speeds (an HOV makes ~1.5)
inline constexpr double kMaxYawRate = 1.0;          ///< rad/s
inline constexpr double kMaxIntegrationStep = 0.1;  ///< s: control_period / substeps (RK4)
inline constexpr long long kMaxSteps = 100'000'000; ///< duration / control_period (an int, with room)

/// Which controller closes the loop: the paper's cascade (kinematics MPC -> adaptive dynamics ->
/// allocator) or its NMPC baseline (thrusts directly from the pose error, section 4.2).
enum class ControllerType { kCascade, kNmpc };
const char* to_string(ControllerType type);

struct Scenario {
  std::string name;
  std::string description;
  std::filesystem::path file;
  double duration = 200.0;        ///< s
  double control_period = 0.1;    ///< T (s)
  std::uint64_t seed = 1;
  vehicle::VehicleParams vehicle;
  alloc::ThrusterConfiguration thrusters;
  vehicle::SimulatorParams simulator;
  Pose initial_pose = Pose::Zero();
  BodySpeed initial_speed_through_water = BodySpeed::Zero();
  env::OceanCurrentParams current;
  ref::ReferenceParams reference;
  std::vector<FaultEvent> faults;  ///< sorted by time
  obs::ObserverParams observer;
  bool use_true_current = false;   ///< feed the true current to the kinematics (observer bypassed)
  kin::KinematicsParams kinematics;
  /// The reference re-timed and re-headed to the fault-aware speed limits (key path_governor;
  /// reference/path_governor.hpp). Off by default.
  ref::GovernorParams governor;
  dyn::AdaptiveParams dynamics;
  /// The controllers' nominal model against the truth (key dynamics.model_error; the default is
  /// vehicle/model_error.hpp's documented error, `exact` the true model). Used by the adaptive
  /// dynamics controller (its initial estimate) and the NMPC (its prediction model).
  vehicle::ModelError model_error;
  alloc::AllocatorParams allocator;
  ControllerType controller = ControllerType::kCascade;  ///< key controller.type: cascade | nmpc
  nmpc::NmpcParams nmpc;           ///< the rest of the controller section when it is nmpc
  std::vector<TimeWindow> settle_windows;  ///< windows whose RMS error the metrics report
  /// The thruster fault detector in the loop (key diagnosis: {enabled, parameters}): its
  /// diagnoses are told to the allocator (or the NMPC) with the reported faults.
  bool diagnosis_enabled = false;
  fdi::DiagnosisParams diagnosis;
  double first_fault_time() const { return faults.empty() ? -1.0 : faults.front().time; }
  /// Number of control steps of the run (duration / control period, rounded).
  int total_steps() const;
  /// Reference points the controller needs per step (k .. k + Np of the kinematics MPC or the NMPC):
  /// what the reference node publishes.
  /// Spacing (s) of those points: the kinematics MPC's prediction step (the control period for the
  /// paper's MPC and the NMPC).
  double preview_spacing() const {
    return controller == ControllerType::kNmpc ? control_period
                                               : kin::KinematicsController::preview_spacing(kinematics, control_period);
  }
  int preview_points_needed() const {
    return controller == ControllerType::kNmpc ? nmpc::NmpcController::preview_points_needed(nmpc)
                                               : kin::KinematicsController::preview_points_needed(kinematics);
  }

  /// One seed drives every random process of a run, each on its own stream. Every process of the
  /// distributed stack derives its stream the same way, so a lockstep run equals the in-process one.
  enum class SeedStream : std::uint64_t { kinematics = 1, allocator = 2, vehicle = 3, current = 4, model_error = 5 };
  std::uint64_t seed_for(SeedStream stream) const;
  /// Whether the seed changes the run: a QPSO swarm (kinematics MPC or allocator of the cascade),
  /// the thrust disturbance, the time-varying current or a random model error. False: every seed
  /// gives the same run.
  bool uses_randomness() const;
  /// A copy with kinematics.seed, allocator.seed and simulator.seed derived from `seed`.
  Scenario with_derived_seeds() const;
  /// The controllers' nominal model: the vehicle with model_error applied (drawn from seed_for(model_error)).
  vehicle::VehicleParams nominal_vehicle() const;
  /// The fault detector's model: the true vehicle, not nominal_vehicle(). The detector (issue 17)
  /// was designed and measured on the exact model; with the default model error its residuals
  /// carry the model's error and it raises false alarms (docs/RESULTS.md, "Adaptation"), so the
  /// model-error axis is the adaptive law's and the NMPC's, not the detector's.
  const vehicle::VehicleParams& detector_vehicle() const { return vehicle; }

  /// Loads and validates; throws ConfigError naming the file and key.
  static Scenario load(const std::filesystem::path& path);
  static Scenario from_yaml(const ConfigNode& node);
};

/// Walks the scenario's fault events in time order: the true fault state (applied by the vehicle)
/// and the reported one (told to the allocator; silent faults change only the true state).
class FaultSchedule {
 public:
  void configure(const std::vector<FaultEvent>& faults, int num_thrusters);
  /// Applies every event due at `time` (s, with 1e-9 tolerance). Never allocates.
  void advance(double time);
  bool true_changed() const { return true_changed_; }      ///< by the last advance()
  bool reported_changed() const { return reported_changed_; }
  const ThrusterVector& true_efficiency() const { return true_; }
  const ThrusterVector& reported_efficiency() const { return reported_; }

 private:
  std::vector<FaultEvent> faults_;
  std::size_t next_ = 0;
  ThrusterVector true_, reported_;
  bool true_changed_ = false, reported_changed_ = false;
};

}  // namespace hov::sim
