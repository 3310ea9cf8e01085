#include "sim/scenario.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace hov::sim {

const char* to_string(ControllerType type) { return type == ControllerType::kNmpc ? "nmpc" : "cascade"; }

namespace {
Vec4 vec4(const std::vector<double>& v) { return Vec4(v[0], v[1], v[2], v[3]); }
}  // namespace

Scenario Scenario::load(const std::filesystem::path& path) { return from_yaml(ConfigNode::load_file(path)); }

Scenario Scenario::from_yaml(const ConfigNode& node) {
  Scenario s;
  s.file = node.file();
  s.name = node.get_string("name", std::filesystem::path(node.file()).stem().string());
  s.description = node.get_string("description", "");
  s.duration = node.get_double("duration", s.duration, 0.1, 1e7);
  s.control_period = node.get_double("control_period", s.control_period, 1e-4, 10.0);
  s.seed = node.get_uint64("seed", s.seed);
  if (s.duration < s.control_period) node.fail("duration", "must be at least one control period");
  if (s.duration / s.control_period > static_cast<double>(kMaxSteps)) {
    node.fail("duration", "duration / control_period = " + std::to_string(s.duration / s.control_period) +
                              " steps: at most " + std::to_string(kMaxSteps));
  }

  const ConfigNode vehicle = node.child("vehicle");
  {
    const auto model_path = vehicle.get_path("model");
    s.vehicle = vehicle::VehicleParams::load(model_path);
    const auto thruster_path = vehicle.get_path("thrusters");
    s.thrusters = alloc::ThrusterConfiguration::load(thruster_path);
    if (s.thrusters.dofs != alloc::dofs_4dof()) {
      vehicle.fail("thrusters", thruster_path.string() + ": the vehicle needs dofs X Y Z N (surge, sway, heave, yaw)");
    }
    if (alloc::numerical_rank(s.thrusters.normalised) < static_cast<int>(s.thrusters.dofs.size())) {
      vehicle.fail("thrusters", thruster_path.string() +
                                    ": the thrusters cannot produce X, Y, Z and N independently (the effectiveness "
                                    "matrix is rank deficient: some DOF is tied to another)");
    }
    if (s.thrusters.thrusters.empty()) {
      vehicle.fail("thrusters", thruster_path.string() +
                                    ": the vehicle needs a thruster geometry (positions, directions, max thrusts), "
                                    "not a normalised matrix");
    }
    s.simulator.substeps = vehicle.get_int("substeps", s.simulator.substeps, 1, 1000);
    s.simulator.thrust_limit = vehicle.get_double("thrust_limit", s.simulator.thrust_limit, 0.0, 1e3);
    s.simulator.thrust_disturbance = vehicle.get_double("thrust_disturbance", 0.0, 0.0, 1.0);
    // The RK4 substep: beyond ~0.1 s the integration of the model's added-mass dynamics is no longer
    // accurate (and at seconds it diverges to non-finite states).
    if (s.control_period / s.simulator.substeps > kMaxIntegrationStep) {
      vehicle.fail("substeps", "control_period / substeps = " + std::to_string(s.control_period / s.simulator.substeps) +
                                   " s: at most " + std::to_string(kMaxIntegrationStep) + " s per RK4 substep");
    }
    // Position within the deepest ocean's reach of the origin (m), heading within two turns (rad).
    s.initial_pose = vec4(vehicle.get_doubles("initial_pose", {0, 0, 0, 0}, 4, -kMaxDistance, kMaxDistance));
    if (std::abs(s.initial_pose(3)) > 2.0 * std::numbers::pi) vehicle.fail("initial_pose", "heading (4th) must be within [-2 pi, 2 pi] rad");
    // Speeds an HOV can have (m/s; the yaw rate in rad/s).
    s.initial_speed_through_water =
        vec4(vehicle.get_doubles("initial_speed_through_water", {0, 0, 0, 0}, 4, -kMaxSpeed, kMaxSpeed));
    if (std::abs(s.initial_speed_through_water(3)) > kMaxYawRate) {
      vehicle.fail("initial_speed_through_water", "yaw rate (4th) must be within [-" + std::to_string(kMaxYawRate) + ", " +
                                                      std::to_string(kMaxYawRate) + "] rad/s");
    }
    vehicle.finish();
  }
  if (auto current = node.optional_child("current")) s.current = env::OceanCurrentParams::from_yaml(*current);
  s.reference = ref::ReferenceParams::from_yaml(node.child("reference"));

  if (auto faults = node.optional_child("faults")) {
    if (!faults->is_sequence()) faults->fail("", "expected a list of {time, efficiency}");
    for (std::size_t i = 0; i < faults->size(); ++i) {
      const ConfigNode f = faults->at(i);
      FaultEvent e;
      e.time = f.get_double_in("time", 0.0, 1e7);
      e.efficiency = f.get_doubles("efficiency", static_cast<std::size_t>(s.thrusters.size()));
      for (double w : e.efficiency) {
        if (w < 0.0 || w > 1.0) f.fail("efficiency", "each efficiency must be in [0, 1]");
      }
      e.reported = f.get_bool("reported", true);
      f.finish();
      s.faults.push_back(e);
    }
    std::stable_sort(s.faults.begin(), s.faults.end(),
                     [](const FaultEvent& a, const FaultEvent& b) { return a.time < b.time; });
  }
  if (auto observer = node.optional_child("observer")) {
    s.use_true_current = observer->get_bool("use_true_current", false);
    s.observer = obs::ObserverParams::from_yaml(*observer);
  }
  if (auto kinematics = node.optional_child("kinematics")) {
    s.kinematics = kin::KinematicsParams::from_yaml(*kinematics);
    const double ratio = s.kinematics.prediction_step / s.control_period;
    if (s.kinematics.prediction_step > 0.0 && (ratio < 1.0 - 1e-9 || std::abs(ratio - std::round(ratio)) > 1e-6)) {
      kinematics->fail("prediction_step", "must be a multiple of control_period (" + std::to_string(s.control_period) + " s)");
    }
    if (s.kinematics.fault_aware.enabled && s.thrusters.rows() != 4) {
      kinematics->fail("fault_aware", "needs a thruster configuration with the rows X Y Z N");
    }
  }
  if (auto governor = node.optional_child("path_governor")) {
    s.governor = ref::GovernorParams::from_yaml(*governor);
    if (s.governor.enabled && !s.kinematics.fault_aware.enabled) {
      governor->fail("enabled", "the path governor reads the fault-aware speed limits: enable kinematics.fault_aware");
    }
  }
  if (auto dynamics = node.optional_child("dynamics")) {
    if (dynamics->has("nominal_model_scale")) {
      dynamics->fail("nominal_model_scale", "replaced by model_error (e.g. model_error: {damping: [s, s, s, s], random: "
                                            "{mass: 0, added_mass: 0, damping: 0}} for velocity coefficients x s)");
    }
    if (auto model_error = dynamics->optional_child("model_error")) s.model_error = vehicle::ModelError::from_yaml(*model_error);
    s.dynamics = dyn::AdaptiveParams::from_yaml(*dynamics);
  }
  if (auto allocator = node.optional_child("allocator")) {
    s.allocator = alloc::AllocatorParams::from_yaml(*allocator);
    if (s.allocator.demand_weight.size() != 0 && s.allocator.demand_weight.size() != s.thrusters.rows()) {
      allocator->fail("demand_weight", "needs one weight per wrench row of the thruster configuration (" +
                                           std::to_string(s.thrusters.rows()) + ")");
    }
  }
  if (auto controller = node.optional_child("controller")) {
    if (!controller->is_map()) controller->fail("", "expected a mapping with a key type (cascade or nmpc)");
    const std::string type = controller->get_choice("type", "cascade", {"cascade", "nmpc"});
    s.controller = type == "nmpc" ? ControllerType::kNmpc : ControllerType::kCascade;
    if (s.controller == ControllerType::kNmpc) {
      s.nmpc = nmpc::NmpcParams::from_yaml(*controller);
    } else {
      controller->finish();
    }
  }
  if (auto diagnosis = node.optional_child("diagnosis")) {
    if (!diagnosis->is_map()) diagnosis->fail("", "expected a mapping: enabled and the detector's parameters");
    s.diagnosis_enabled = diagnosis->get_bool("enabled", true);
    s.diagnosis = fdi::DiagnosisParams::from_yaml(*diagnosis);
    diagnosis->finish();
  }
  if (auto metrics = node.optional_child("metrics")) {
    if (!metrics->is_map()) metrics->fail("", "expected a mapping");
    if (auto windows = metrics->optional_child("settle_windows")) {
      if (!windows->is_sequence()) windows->fail("", "expected a list of [start, end] pairs");
      for (std::size_t i = 0; i < windows->size(); ++i) {
        const ConfigNode w = windows->at(i);
        if (!w.is_sequence() || w.size() != 2) w.fail("", "expected [start, end]");
        TimeWindow tw{w.at(0).as_double(), w.at(1).as_double()};
        if (!(tw.end > tw.start)) w.fail("", "end must be after start");
        if (tw.start < 0.0) w.fail("", "start must be >= 0 s");
        s.settle_windows.push_back(tw);
      }
    }
    metrics->finish();
  }
  node.finish();
  return s;
}

int Scenario::total_steps() const { return static_cast<int>(std::llround(duration / control_period)); }

std::uint64_t Scenario::seed_for(SeedStream stream) const {
  return derive_seed(seed, static_cast<std::uint64_t>(stream));
}

bool Scenario::uses_randomness() const {
  const bool swarm = controller == ControllerType::kCascade &&
                     (kinematics.type == kin::KinematicsType::kQpsoMpc || allocator.method == alloc::Method::kQpso ||
                      allocator.method == alloc::Method::kHybridQpso);
  return swarm || simulator.thrust_disturbance > 0.0 || current.model == env::OceanCurrentParams::Model::kTimeVarying ||
         model_error.random();
}

Scenario Scenario::with_derived_seeds() const {
  Scenario s = *this;
  s.kinematics.seed = seed_for(SeedStream::kinematics);
  s.allocator.seed = seed_for(SeedStream::allocator);
  s.simulator.seed = seed_for(SeedStream::vehicle);
  return s;
}

vehicle::VehicleParams Scenario::nominal_vehicle() const {
  return model_error.apply(vehicle, seed_for(SeedStream::model_error));
}

void FaultSchedule::configure(const std::vector<FaultEvent>& faults, int num_thrusters) {
  faults_ = faults;
  next_ = 0;
  true_ = ThrusterVector::Ones(num_thrusters);
  reported_ = ThrusterVector::Ones(num_thrusters);
  true_changed_ = reported_changed_ = false;
}

void FaultSchedule::advance(double time) {
  true_changed_ = reported_changed_ = false;
  while (next_ < faults_.size() && faults_[next_].time <= time + 1e-9) {
    const FaultEvent& fault = faults_[next_];
    for (int i = 0; i < true_.size(); ++i) {
      true_(i) = fault.efficiency[static_cast<std::size_t>(i)];
      if (fault.reported) reported_(i) = fault.efficiency[static_cast<std::size_t>(i)];
    }
    true_changed_ = true;
    reported_changed_ = reported_changed_ || fault.reported;
    ++next_;
  }
}

}  // namespace hov::sim
