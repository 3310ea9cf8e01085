#pragma once
// Thruster geometry -> effectiveness matrix -> normalised configuration matrix B_bar (paper
// section 3.1, eq. 33; Omerdic and Roberts 2004 normalisation).
//
// Conventions. Body frame x forward, y starboard, z down (core/types.hpp). A thruster i at
// position r_i (m) pushing along the unit direction d_i with maximum thrust F_i (N) is commanded
// with a normalised thrust T_i in [-1, 1]; it produces the 6-DOF wrench
//     F_i * T_i * [d_i ; r_i x d_i]        rows X Y Z K M N  (N, N m).
// The effectiveness matrix keeps the rows of the controlled DOFs (X Y Z N for the 4-DOF
// vehicle). Each controlled row j is then normalised by s_j = sum_i |effectiveness(j, i)|, the
// largest force/moment the thrusters could produce on that DOF alone, so that the allocator works
// on the dimensionless B_bar = diag(1/s) * effectiveness and tau_bar = tau / s (eq. 33:
// tau_bar = B_bar T_bar). This is exactly the normalisation of the paper's printed B_bar (each
// of its rows sums to 1 in absolute value).
#include <Eigen/Core>

#include <filesystem>
#include <string>
#include <vector>

#include "core/config.hpp"
#include "core/types.hpp"

namespace hov::alloc {

/// m x n matrix with m <= kMaxWrenchRows (6) rows and n <= kMaxThrusters columns, stored inline.
using EffectivenessMatrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, kMaxWrenchRows, kMaxThrusters>;
/// Wrench in the rows of a configuration (4 or 6 entries), stored inline.
using WrenchVector = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, kMaxWrenchRows, 1>;

/// Degrees of freedom in the canonical 6-DOF order (rows of effectiveness_6dof).
enum class Dof { kX = 0, kY = 1, kZ = 2, kK = 3, kM = 4, kN = 5 };
const char* to_string(Dof);
/// The 4-DOF vehicle of the paper: surge, sway, heave, yaw.
std::vector<Dof> dofs_4dof();
/// All six DOFs X Y Z K M N.
std::vector<Dof> dofs_6dof();

/// Bounds on what a thruster file may say (ThrusterConfiguration::from_yaml).
inline constexpr double kMaxThrusterArm = 100.0;   ///< m: |position| per axis, from the centre of gravity
inline constexpr double kMaxThrusterForce = 1e7;   ///< N: max_thrust (a ship's azimuth thruster makes ~1e6)

struct Thruster {
  std::string name;
  Vec3 position = Vec3::Zero();   ///< m, body frame (x fwd, y stbd, z down)
  Vec3 direction = Vec3::UnitX(); ///< unit vector of positive thrust (from_geometry normalises it)
  double max_thrust = 0.0;        ///< N, > 0: the thrust at T = 1
};

struct ThrusterConfiguration {
  std::string name;
  std::vector<Thruster> thrusters;  ///< empty for a verbatim matrix configuration
  /// The rows of `effectiveness` / `normalised`, a subsequence of X Y Z K M N in that order.
  std::vector<Dof> dofs;
  /// 6 x n, rows X Y Z K M N: column i = max_thrust_i * [d_i ; r_i x d_i] (N, N m per unit
  /// normalised thrust). For a verbatim matrix configuration: the matrix itself when it has all
  /// six rows, otherwise 0 x n (the geometry is unknown).
  EffectivenessMatrix effectiveness_6dof;
  /// The rows of the controlled DOFs (`dofs`); for the 4-DOF vehicle rows X Y Z N (4 x n).
  EffectivenessMatrix effectiveness;
  /// Per controlled DOF, sum_i |effectiveness(j, i)| (N or N m): tau_bar = tau / wrench_scale.
  /// All ones for a verbatim matrix configuration.
  WrenchVector wrench_scale;
  /// B_bar = diag(1 / wrench_scale) * effectiveness (dimensionless; the allocator works on this).
  EffectivenessMatrix normalised;

  int size() const { return static_cast<int>(normalised.cols()); }
  int rows() const { return static_cast<int>(normalised.rows()); }

  /// Builds the 4-DOF (X Y Z N) configuration of a thruster layout. Directions are normalised
  /// to unit length (any non-zero vector is accepted here; the YAML reader is stricter).
  /// Throws std::invalid_argument on: no thrusters, more than kMaxThrusters, a non-finite
  /// position/direction/max thrust, a zero direction, a non-positive max thrust, or a controlled
  /// DOF that no thruster acts on (its row would be zero and could not be normalised).
  static ThrusterConfiguration from_geometry(std::string name, std::vector<Thruster> thrusters);
  /// As above for any subsequence `dofs` of X Y Z K M N.
  static ThrusterConfiguration from_geometry(std::string name, std::vector<Thruster> thrusters,
                                             const std::vector<Dof>& dofs);
  /// A verbatim B_bar (e.g. the paper's 6 x 6 matrix); wrench_scale = ones. Rows are taken as
  /// X Y Z K M N (6 rows) or X Y Z N (4 rows). Throws std::invalid_argument on another row
  /// count, no columns, more than kMaxThrusters columns or a non-finite entry.
  static ThrusterConfiguration from_normalised_matrix(std::string name, const Eigen::MatrixXd& b_bar);
  static ThrusterConfiguration from_normalised_matrix(std::string name, const Eigen::MatrixXd& b_bar,
                                                      const std::vector<Dof>& dofs);

  /// Reads a configuration mapping:
  ///   name: <string>                      (required)
  ///   dofs: X Y Z N                       (required; DOF letters in the order X Y Z K M N,
  ///                                        one string separated by spaces or commas, or a
  ///                                        YAML list: [X, Y, Z, N])
  /// and exactly one of
  ///   thrusters:                          (a list of mappings, 1..kMaxThrusters entries)
  ///     - {name: <string>, position: [x, y, z], direction: [dx, dy, dz], max_thrust: <N, > 0>}
  ///   normalised_matrix:                  (a list of rows, one per DOF, each a list of numbers)
  ///     - [ ... ]
  /// A thruster direction must have unit length to within 1e-3 (so that a typo such as
  /// [1, 0, 1] is caught); it is then normalised exactly. Unknown keys, wrong types, wrong
  /// lengths and bad values throw hov::ConfigError naming the file and the key. Calls finish()
  /// on `node` (the mapping is the whole configuration).
  static ThrusterConfiguration from_yaml(const ConfigNode& node);
  /// ConfigNode::load_file + from_yaml + finish().
  static ThrusterConfiguration load(const std::filesystem::path& path);

  /// tau_bar = tau / wrench_scale for the rows of this configuration: the X Y Z N entries of the
  /// 4-DOF wrench go to those rows, and rows K and M (roll and pitch, held at zero in this
  /// vehicle model) get a zero demand. No allocation.
  WrenchVector normalise(const Wrench& tau_si) const;
  /// The inverse mapping: tau = tau_bar * wrench_scale, X Y Z N picked out of the rows (a row
  /// that the configuration does not have gives 0; K and M are dropped). No allocation.
  Wrench to_si(const WrenchVector& tau_bar) const;
  /// SI wrench [X Y Z N] produced by normalised thrusts T with true efficiencies w:
  /// effectiveness * diag(w) * T (rows mapped as in to_si). No allocation.
  Wrench wrench_si(const ThrusterVector& thrust, const ThrusterVector& efficiency) const;
};

/// Numerical rank of `b` from its singular values: #{sigma_i > tol * sigma_max} (0 for a zero
/// matrix).
int numerical_rank(const EffectivenessMatrix& b, double tol = 1e-9);

/// true if B_bar * diag(w) has full row rank (every controlled DOF independently controllable).
bool controllable(const EffectivenessMatrix& b, const ThrusterVector& efficiency, double tol = 1e-9);

}  // namespace hov::alloc
