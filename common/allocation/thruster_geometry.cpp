#include "allocation/thruster_geometry.hpp"

#include <Eigen/Geometry>
#include <Eigen/SVD>

#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>

namespace hov::alloc {

namespace {

constexpr double kDirectionZero = 1e-9;       // a direction shorter than this is "zero"
constexpr double kYamlUnitTolerance = 1e-3;   // | |d| - 1 | allowed in a YAML file

bool finite(const Vec3& v) { return v.allFinite(); }

void check_dofs(const std::vector<Dof>& dofs) {
  if (dofs.empty()) throw std::invalid_argument("no controlled DOF given");
  if (static_cast<int>(dofs.size()) > kMaxWrenchRows) throw std::invalid_argument("more than 6 DOF given");
  for (std::size_t i = 1; i < dofs.size(); ++i) {
    if (static_cast<int>(dofs[i]) <= static_cast<int>(dofs[i - 1])) {
      throw std::invalid_argument("DOFs must be distinct and in the order X Y Z K M N");
    }
  }
}

/// Index of row `dof` in `dofs`, or -1.
int row_of(const std::vector<Dof>& dofs, Dof dof) {
  for (std::size_t i = 0; i < dofs.size(); ++i) {
    if (dofs[i] == dof) return static_cast<int>(i);
  }
  return -1;
}

/// Index of `dof` in the 4-DOF wrench [X Y Z N], or -1 for K and M.
int wrench_index(Dof dof) {
  switch (dof) {
    case Dof::kX: return 0;
    case Dof::kY: return 1;
    case Dof::kZ: return 2;
    case Dof::kN: return 3;
    default: return -1;
  }
}

std::vector<Dof> parse_dofs(const ConfigNode& node) {
  // The DOF letters, from a string ("X Y Z N", "X,Y,Z,N") or a YAML list ([X, Y, Z, N]).
  std::vector<std::string> tokens;
  if (const auto child = node.optional_child("dofs"); child && child->is_sequence()) {
    for (std::size_t i = 0; i < child->size(); ++i) {
      const ConfigNode item = child->at(i);
      if (!item.is_scalar()) node.fail("dofs", "item " + std::to_string(i) + " is not a DOF letter");
      tokens.push_back(item.as_string());
    }
  } else {
    std::string token;
    for (char c : node.get_string("dofs")) {
      if (c == ' ' || c == ',' || c == '\t') {
        if (!token.empty()) tokens.push_back(token);
        token.clear();
      } else {
        token += c;
      }
    }
    if (!token.empty()) tokens.push_back(token);
  }
  std::vector<Dof> dofs;
  static const char* names[] = {"X", "Y", "Z", "K", "M", "N"};
  for (const std::string& token : tokens) {
    int found = -1;
    for (int i = 0; i < 6; ++i) {
      if (token == names[i]) found = i;
    }
    if (found < 0) node.fail("dofs", "unknown DOF '" + token + "'; expected letters out of X Y Z K M N");
    dofs.push_back(static_cast<Dof>(found));
  }
  try {
    check_dofs(dofs);
  } catch (const std::invalid_argument& e) {
    node.fail("dofs", e.what());
  }
  return dofs;
}

ThrusterConfiguration normalise_rows(ThrusterConfiguration cfg) {
  const int m = static_cast<int>(cfg.effectiveness.rows());
  cfg.wrench_scale.resize(m);
  for (int j = 0; j < m; ++j) {
    const double s = cfg.effectiveness.row(j).cwiseAbs().sum();
    if (!(s > 0.0) || !std::isfinite(s)) {
      throw std::invalid_argument(std::string("no thruster acts on DOF ") + to_string(cfg.dofs[j]) +
                                  " (its effectiveness row is zero)");
    }
    cfg.wrench_scale(j) = s;
  }
  cfg.normalised = cfg.wrench_scale.cwiseInverse().asDiagonal() * cfg.effectiveness;
  return cfg;
}

}  // namespace

const char* to_string(Dof dof) {
  switch (dof) {
    case Dof::kX: return "X";
    case Dof::kY: return "Y";
    case Dof::kZ: return "Z";
    case Dof::kK: return "K";
    case Dof::kM: return "M";
    case Dof::kN: return "N";
  }
  return "?";
}

std::vector<Dof> dofs_4dof() { return {Dof::kX, Dof::kY, Dof::kZ, Dof::kN}; }
std::vector<Dof> dofs_6dof() { return {Dof::kX, Dof::kY, Dof::kZ, Dof::kK, Dof::kM, Dof::kN}; }

ThrusterConfiguration ThrusterConfiguration::from_geometry(std::string name, std::vector<Thruster> thrusters) {
  return from_geometry(std::move(name), std::move(thrusters), dofs_4dof());
}

ThrusterConfiguration ThrusterConfiguration::from_geometry(std::string name, std::vector<Thruster> thrusters,
                                                           const std::vector<Dof>& dofs) {
  check_dofs(dofs);
  if (thrusters.empty()) throw std::invalid_argument("thruster configuration '" + name + "' has no thrusters");
  if (static_cast<int>(thrusters.size()) > kMaxThrusters) {
    throw std::invalid_argument("thruster configuration '" + name + "' has " + std::to_string(thrusters.size()) +
                                " thrusters; at most " + std::to_string(kMaxThrusters) + " are supported");
  }
  const int n = static_cast<int>(thrusters.size());
  ThrusterConfiguration cfg;
  cfg.name = std::move(name);
  cfg.dofs = dofs;
  cfg.effectiveness_6dof.resize(6, n);
  for (int i = 0; i < n; ++i) {
    Thruster& t = thrusters[static_cast<std::size_t>(i)];
    const std::string label = "thruster " + std::to_string(i) + " ('" + t.name + "')";
    if (!finite(t.position)) throw std::invalid_argument(label + ": non-finite position");
    if (!finite(t.direction)) throw std::invalid_argument(label + ": non-finite direction");
    const double norm = t.direction.norm();
    if (!(norm > kDirectionZero)) throw std::invalid_argument(label + ": zero direction");
    if (!std::isfinite(t.max_thrust) || !(t.max_thrust > 0.0)) {
      throw std::invalid_argument(label + ": max_thrust must be a finite positive number");
    }
    t.direction /= norm;
    const Vec3 moment = t.position.cross(t.direction);
    cfg.effectiveness_6dof.col(i).head<3>() = t.max_thrust * t.direction;
    cfg.effectiveness_6dof.col(i).tail<3>() = t.max_thrust * moment;
  }
  const int m = static_cast<int>(dofs.size());
  cfg.effectiveness.resize(m, n);
  for (int j = 0; j < m; ++j) cfg.effectiveness.row(j) = cfg.effectiveness_6dof.row(static_cast<int>(dofs[j]));
  cfg.thrusters = std::move(thrusters);
  return normalise_rows(std::move(cfg));
}

ThrusterConfiguration ThrusterConfiguration::from_normalised_matrix(std::string name, const Eigen::MatrixXd& b_bar) {
  if (b_bar.rows() == 6) return from_normalised_matrix(std::move(name), b_bar, dofs_6dof());
  if (b_bar.rows() == 4) return from_normalised_matrix(std::move(name), b_bar, dofs_4dof());
  throw std::invalid_argument("normalised matrix '" + name + "' has " + std::to_string(b_bar.rows()) +
                              " rows; give its DOFs explicitly unless it has 4 (X Y Z N) or 6 (X Y Z K M N)");
}

ThrusterConfiguration ThrusterConfiguration::from_normalised_matrix(std::string name, const Eigen::MatrixXd& b_bar,
                                                                    const std::vector<Dof>& dofs) {
  check_dofs(dofs);
  if (b_bar.rows() != static_cast<Eigen::Index>(dofs.size())) {
    throw std::invalid_argument("normalised matrix '" + name + "' has " + std::to_string(b_bar.rows()) +
                                " rows for " + std::to_string(dofs.size()) + " DOFs");
  }
  if (b_bar.cols() < 1 || b_bar.cols() > kMaxThrusters) {
    throw std::invalid_argument("normalised matrix '" + name + "' must have 1.." + std::to_string(kMaxThrusters) +
                                " columns, has " + std::to_string(b_bar.cols()));
  }
  if (!b_bar.allFinite()) throw std::invalid_argument("normalised matrix '" + name + "' has a non-finite entry");
  ThrusterConfiguration cfg;
  cfg.name = std::move(name);
  cfg.dofs = dofs;
  cfg.effectiveness = b_bar;
  cfg.normalised = b_bar;
  cfg.wrench_scale = WrenchVector::Ones(b_bar.rows());
  if (dofs.size() == 6) {
    cfg.effectiveness_6dof = b_bar;
  } else {
    cfg.effectiveness_6dof.resize(0, b_bar.cols());
  }
  return cfg;
}

ThrusterConfiguration ThrusterConfiguration::from_yaml(const ConfigNode& node) {
  if (!node.is_map()) node.fail("", "expected a mapping with name, dofs and thrusters or normalised_matrix");
  const std::string name = node.get_string("name");
  const std::vector<Dof> dofs = parse_dofs(node);
  const bool has_thrusters = node.has("thrusters");
  const bool has_matrix = node.has("normalised_matrix");
  if (has_thrusters == has_matrix) {
    node.fail(has_thrusters ? "normalised_matrix" : "",
              "give exactly one of 'thrusters' (a geometry) or 'normalised_matrix' (a verbatim B_bar)");
  }
  if (has_thrusters) {
    const ConfigNode list = node.child("thrusters");
    if (!list.is_sequence()) node.fail("thrusters", "expected a list of thrusters");
    if (list.size() == 0) node.fail("thrusters", "expected at least one thruster");
    if (static_cast<int>(list.size()) > kMaxThrusters) {
      node.fail("thrusters", "at most " + std::to_string(kMaxThrusters) + " thrusters are supported, got " +
                                 std::to_string(list.size()));
    }
    std::vector<Thruster> thrusters;
    for (std::size_t i = 0; i < list.size(); ++i) {
      const ConfigNode item = list.at(i);
      if (!item.is_map()) item.fail("", "expected a mapping {name, position, direction, max_thrust}");
      Thruster t;
      t.name = item.get_string("name");
      for (const Thruster& other : thrusters) {
        if (other.name == t.name) item.fail("name", "duplicate thruster name '" + t.name + "'");
      }
      const auto p = item.get_doubles_in("position", 3, -kMaxThrusterArm, kMaxThrusterArm);
      const auto d = item.get_doubles("direction", 3);
      t.position = Vec3(p[0], p[1], p[2]);
      t.direction = Vec3(d[0], d[1], d[2]);
      const double norm = t.direction.norm();
      if (std::abs(norm - 1.0) > kYamlUnitTolerance) {
        std::ostringstream msg;
        msg << "direction must be a unit vector (length 1 +/- " << kYamlUnitTolerance << "), has length " << norm;
        item.fail("direction", msg.str());
      }
      t.direction /= norm;
      t.max_thrust = item.get_double_in("max_thrust", 0.0, kMaxThrusterForce);
      if (!(t.max_thrust > 0.0)) item.fail("max_thrust", "must be positive (N), got " + std::to_string(t.max_thrust));
      item.finish();
      thrusters.push_back(std::move(t));
    }
    node.finish();
    try {
      return from_geometry(name, std::move(thrusters), dofs);
    } catch (const std::invalid_argument& e) {
      node.fail("thrusters", e.what());
    }
  }
  const ConfigNode rows = node.child("normalised_matrix");
  if (!rows.is_sequence()) node.fail("normalised_matrix", "expected a list of rows");
  if (rows.size() != dofs.size()) {
    node.fail("normalised_matrix", "expected " + std::to_string(dofs.size()) + " rows (one per DOF in 'dofs'), got " +
                                       std::to_string(rows.size()));
  }
  Eigen::MatrixXd b;
  for (std::size_t j = 0; j < rows.size(); ++j) {
    const ConfigNode row = rows.at(j);
    if (!row.is_sequence()) row.fail("", "expected a list of numbers");
    if (j == 0) {
      if (row.size() < 1 || static_cast<int>(row.size()) > kMaxThrusters) {
        row.fail("", "expected 1.." + std::to_string(kMaxThrusters) + " columns, got " + std::to_string(row.size()));
      }
      b.resize(static_cast<Eigen::Index>(rows.size()), static_cast<Eigen::Index>(row.size()));
    } else if (row.size() != static_cast<std::size_t>(b.cols())) {
      row.fail("", "expected " + std::to_string(b.cols()) + " columns like the first row, got " +
                       std::to_string(row.size()));
    }
    for (std::size_t i = 0; i < row.size(); ++i) {
      b(static_cast<Eigen::Index>(j), static_cast<Eigen::Index>(i)) = row.at(i).as_double();
    }
  }
  node.finish();
  try {
    return from_normalised_matrix(name, b, dofs);
  } catch (const std::invalid_argument& e) {
    node.fail("normalised_matrix", e.what());
  }
}

ThrusterConfiguration ThrusterConfiguration::load(const std::filesystem::path& path) {
  const ConfigNode node = ConfigNode::load_file(path);
  ThrusterConfiguration cfg = from_yaml(node);
  node.finish();
  return cfg;
}

WrenchVector ThrusterConfiguration::normalise(const Wrench& tau_si) const {
  const int m = rows();
  WrenchVector out(m);
  for (int j = 0; j < m; ++j) {
    const int k = wrench_index(dofs[static_cast<std::size_t>(j)]);
    out(j) = k < 0 ? 0.0 : tau_si(k) / wrench_scale(j);
  }
  return out;
}

Wrench ThrusterConfiguration::to_si(const WrenchVector& tau_bar) const {
  Wrench out = Wrench::Zero();
  static constexpr Dof kWrenchDofs[4] = {Dof::kX, Dof::kY, Dof::kZ, Dof::kN};
  for (int k = 0; k < 4; ++k) {
    const int j = row_of(dofs, kWrenchDofs[k]);
    if (j >= 0 && j < tau_bar.size()) out(k) = tau_bar(j) * wrench_scale(j);
  }
  return out;
}

Wrench ThrusterConfiguration::wrench_si(const ThrusterVector& thrust, const ThrusterVector& efficiency) const {
  const int m = rows();
  const int n = size();
  WrenchVector tau(m);
  tau.setZero();
  if (thrust.size() == n && efficiency.size() == n) {
    for (int i = 0; i < n; ++i) tau += effectiveness.col(i) * (efficiency(i) * thrust(i));
  } else {
    tau.setConstant(std::numeric_limits<double>::quiet_NaN());
  }
  // effectiveness is in SI already: map rows without rescaling.
  Wrench out = Wrench::Zero();
  static constexpr Dof kWrenchDofs[4] = {Dof::kX, Dof::kY, Dof::kZ, Dof::kN};
  for (int k = 0; k < 4; ++k) {
    const int j = row_of(dofs, kWrenchDofs[k]);
    if (j >= 0) out(k) = tau(j);
  }
  return out;
}

int numerical_rank(const EffectivenessMatrix& b, double tol) {
  if (b.size() == 0) return 0;
  Eigen::JacobiSVD<EffectivenessMatrix> svd(b);
  const auto& s = svd.singularValues();
  if (s.size() == 0 || !(s(0) > 0.0)) return 0;
  int rank = 0;
  for (Eigen::Index i = 0; i < s.size(); ++i) {
    if (s(i) > tol * s(0)) ++rank;
  }
  return rank;
}

bool controllable(const EffectivenessMatrix& b, const ThrusterVector& efficiency, double tol) {
  if (efficiency.size() != b.cols() || b.rows() == 0) return false;
  const EffectivenessMatrix be = b * efficiency.asDiagonal();
  return numerical_rank(be, tol) == b.rows();
}

}  // namespace hov::alloc
