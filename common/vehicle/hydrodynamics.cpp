#include "vehicle/hydrodynamics.hpp"

#include <Eigen/Cholesky>
#include <cmath>
#include <stdexcept>

namespace hov::vehicle {

namespace {
// clang-format off
const std::array<HydroTermSpec, kNumHydroTerms> kTerms = {{
    {"X_uu", 0, 2, Monomial::kUAbsU,  "u|u|"},
    {"X_vv", 0, 2, Monomial::kVV,     "v^2"},
    {"X_ww", 0, 2, Monomial::kWW,     "w^2"},
    {"X_uw", 0, 2, Monomial::kUW,     "u w"},
    {"X_vr", 0, 3, Monomial::kVR,     "v r"},
    {"X_rr", 0, 4, Monomial::kRR,     "r^2"},
    {"Y_v",  1, 2, Monomial::kAbsUV,  "|u| v"},
    {"Y_r",  1, 3, Monomial::kAbsUR,  "|u| r"},
    {"Y_vv", 1, 2, Monomial::kVAbsV,  "v|v|"},
    {"Y_vr", 1, 3, Monomial::kVAbsR,  "v|r|"},
    {"Y_rr", 1, 4, Monomial::kRAbsR,  "r|r|"},
    {"Y_vw", 1, 2, Monomial::kVW,     "v w"},
    {"Z_w",  2, 2, Monomial::kAbsUW,  "|u| w"},
    {"Z_absw", 2, 2, Monomial::kUAbsW, "u|w|"},
    {"Z_ww", 2, 2, Monomial::kWAbsW,  "w|w|"},
    {"Z_vv", 2, 2, Monomial::kVV,     "v^2"},
    {"Z_vw", 2, 2, Monomial::kAbsVW,  "|v| w"},
    {"Z_rr", 2, 4, Monomial::kRR,     "r^2"},
    {"Z_vr", 2, 3, Monomial::kVR,     "v r"},
    {"N_v",  3, 3, Monomial::kAbsUV,  "|u| v"},
    {"N_r",  3, 4, Monomial::kAbsUR,  "|u| r"},
    {"N_vv", 3, 3, Monomial::kVAbsV,  "v|v|"},
    {"N_vr", 3, 4, Monomial::kAbsVR,  "|v| r"},
    {"N_rr", 3, 5, Monomial::kRAbsR,  "r|r|"},
    {"N_vw", 3, 3, Monomial::kVW,     "v w"},
}};
// The paper's velocity derivatives (section 4, primed x 10^3), read as NOTES item 5 says.
constexpr std::array<double, kNumHydroTerms> kPaperVelocityCoefficients = {
    -31.17, 3.44, 27.39, 8.06, 13.56, 9.267,
    -251.81, 1.827, -306.12, -137.78, 1.25, 263.41,
    -101.67, 37.25, -337.0, -38.04, 73.93, -55.75, 93.37,
    -65.04, -39.94, 31.72, -97.93, -6.699, -18.606};
// clang-format on

double monomial(Monomial kind, const BodySpeed& nu) {
  const double u = nu(0), v = nu(1), w = nu(2), r = nu(3);
  switch (kind) {
    case Monomial::kUAbsU: return u * std::abs(u);
    case Monomial::kVV: return v * v;
    case Monomial::kWW: return w * w;
    case Monomial::kUW: return u * w;
    case Monomial::kVR: return v * r;
    case Monomial::kRR: return r * r;
    case Monomial::kAbsUV: return std::abs(u) * v;
    case Monomial::kAbsUR: return std::abs(u) * r;
    case Monomial::kVAbsV: return v * std::abs(v);
    case Monomial::kVAbsR: return v * std::abs(r);
    case Monomial::kRAbsR: return r * std::abs(r);
    case Monomial::kVW: return v * w;
    case Monomial::kAbsUW: return std::abs(u) * w;
    case Monomial::kUAbsW: return u * std::abs(w);
    case Monomial::kWAbsW: return w * std::abs(w);
    case Monomial::kAbsVW: return std::abs(v) * w;
    case Monomial::kAbsVR: return std::abs(v) * r;
  }
  return 0.0;
}
/// d monomial / d nu, with d|x|/dx = sign(x) (0 at x = 0).
Vec4 monomial_gradient(Monomial kind, const BodySpeed& nu) {
  const double u = nu(0), v = nu(1), w = nu(2), r = nu(3);
  auto sign = [](double x) { return x > 0.0 ? 1.0 : x < 0.0 ? -1.0 : 0.0; };
  switch (kind) {
    case Monomial::kUAbsU: return Vec4(2.0 * std::abs(u), 0.0, 0.0, 0.0);
    case Monomial::kVV: return Vec4(0.0, 2.0 * v, 0.0, 0.0);
    case Monomial::kWW: return Vec4(0.0, 0.0, 2.0 * w, 0.0);
    case Monomial::kUW: return Vec4(w, 0.0, u, 0.0);
    case Monomial::kVR: return Vec4(0.0, r, 0.0, v);
    case Monomial::kRR: return Vec4(0.0, 0.0, 0.0, 2.0 * r);
    case Monomial::kAbsUV: return Vec4(sign(u) * v, std::abs(u), 0.0, 0.0);
    case Monomial::kAbsUR: return Vec4(sign(u) * r, 0.0, 0.0, std::abs(u));
    case Monomial::kVAbsV: return Vec4(0.0, 2.0 * std::abs(v), 0.0, 0.0);
    case Monomial::kVAbsR: return Vec4(0.0, std::abs(r), 0.0, v * sign(r));
    case Monomial::kRAbsR: return Vec4(0.0, 0.0, 0.0, 2.0 * std::abs(r));
    case Monomial::kVW: return Vec4(0.0, w, v, 0.0);
    case Monomial::kAbsUW: return Vec4(sign(u) * w, 0.0, std::abs(u), 0.0);
    case Monomial::kUAbsW: return Vec4(std::abs(w), 0.0, u * sign(w), 0.0);
    case Monomial::kWAbsW: return Vec4(0.0, 0.0, 2.0 * std::abs(w), 0.0);
    case Monomial::kAbsVW: return Vec4(0.0, sign(v) * w, std::abs(v), 0.0);
    case Monomial::kAbsVR: return Vec4(0.0, sign(v) * r, 0.0, std::abs(v));
  }
  return Vec4::Zero();
}
}  // namespace

const std::array<HydroTermSpec, kNumHydroTerms>& hydro_terms() { return kTerms; }

const std::vector<std::string>& parameter_names() {
  static const std::vector<std::string> names = [] {
    std::vector<std::string> n = {"m11", "m22", "m33", "m44", "m24", "m_rb"};
    for (const auto& term : kTerms) n.emplace_back(term.name);
    return n;
  }();
  return names;
}

VehicleParams VehicleParams::from_yaml(const ConfigNode& node) {
  // An empty, comment-only or '~' file is not "the defaults": it is a mistake.
  if (!node.is_map()) node.fail("", "expected a mapping (name, mass, length, ..., added_mass, damping); the file is empty or not a mapping");
  VehicleParams p;
  p.velocity_coefficients = kPaperVelocityCoefficients;
  p.name = node.get_string("name", p.name);
  p.mass = node.get_double("mass", p.mass, 1.0, 1e7);
  p.length = node.get_double("length", p.length, 0.1, 1000.0);
  p.width = node.get_double("width", p.width, 0.1, 1000.0);
  p.height = node.get_double("height", p.height, 0.1, 1000.0);
  p.water_density = node.get_double("water_density", p.water_density, 900.0, 1100.0);
  p.yaw_inertia = node.get_double("yaw_inertia", 0.0, 0.0, 1e12);
  if (auto added = node.optional_child("added_mass")) {
    p.X_udot = added->get_double("X_udot", p.X_udot, -kMaxPrimedCoefficient, kMaxPrimedCoefficient);
    p.Y_vdot = added->get_double("Y_vdot", p.Y_vdot, -kMaxPrimedCoefficient, kMaxPrimedCoefficient);
    p.Y_rdot = added->get_double("Y_rdot", p.Y_rdot, -kMaxPrimedCoefficient, kMaxPrimedCoefficient);
    p.Z_wdot = added->get_double("Z_wdot", p.Z_wdot, -kMaxPrimedCoefficient, kMaxPrimedCoefficient);
    p.N_vdot = added->get_double("N_vdot", p.N_vdot, -kMaxPrimedCoefficient, kMaxPrimedCoefficient);
    p.N_rdot = added->get_double("N_rdot", p.N_rdot, -kMaxPrimedCoefficient, kMaxPrimedCoefficient);
    added->finish();
    if (std::abs(p.Y_rdot - p.N_vdot) > 1e-12) {
      added->fail("N_vdot", "must equal Y_rdot (the added-mass matrix is symmetric)");
    }
  }
  if (auto damping = node.optional_child("damping")) {
    for (std::size_t i = 0; i < kTerms.size(); ++i) {
      p.velocity_coefficients[i] = damping->get_double(kTerms[i].name, p.velocity_coefficients[i], -kMaxPrimedCoefficient,
                                                         kMaxPrimedCoefficient);
    }
    damping->finish();
  }
  node.finish();
  return p;
}

VehicleParams VehicleParams::load(const std::filesystem::path& path) {
  return from_yaml(ConfigNode::load_file(path));
}

void HydrodynamicModel::configure(const VehicleParams& p) {
  if (!(p.mass > 0) || !(p.length > 0) || !(p.water_density > 0)) {
    throw std::invalid_argument("vehicle: mass, length and water_density must be positive");
  }
  const double half_rho = 0.5 * p.water_density;
  auto scale = [&](int power) { return 1e-3 * half_rho * std::pow(p.length, power); };
  const int n = kInertiaParams + static_cast<int>(kTerms.size());
  theta_.resize(n);
  scale_.resize(n);
  const double iz = p.yaw_inertia > 0 ? p.yaw_inertia : p.box_yaw_inertia();
  // Inertia parameters in primed units: theta' = SI / scale.
  const double s3 = scale(3), s4 = scale(4), s5 = scale(5);
  theta_(0) = (p.mass - p.X_udot * s3) / s3;  // m11
  theta_(1) = (p.mass - p.Y_vdot * s3) / s3;  // m22
  theta_(2) = (p.mass - p.Z_wdot * s3) / s3;  // m33
  theta_(3) = (iz - p.N_rdot * s5) / s5;      // m44
  theta_(4) = -p.Y_rdot;                      // m24 (primed, scale L^4)
  theta_(5) = p.mass / s3;                    // m_rb of the Coriolis terms
  scale_(0) = s3;
  scale_(1) = s3;
  scale_(2) = s3;
  scale_(3) = s5;
  scale_(4) = s4;
  scale_(5) = s3;
  for (std::size_t k = 0; k < kTerms.size(); ++k) {
    const int i = kInertiaParams + static_cast<int>(k);
    theta_(i) = p.velocity_coefficients[k];
    scale_(i) = scale(kTerms[k].length_power);
  }
  mass_ = mass_matrix(theta_);
  Eigen::LLT<Mat4> llt(mass_);
  if (llt.info() != Eigen::Success) throw std::invalid_argument("vehicle: mass matrix M is not positive definite");
  mass_inverse_ = llt.solve(Mat4::Identity());
}

Mat4 HydrodynamicModel::mass_matrix(const ParameterVector& theta) const {
  Mat4 m = Mat4::Zero();
  m(0, 0) = theta(0) * scale_(0);
  m(1, 1) = theta(1) * scale_(1);
  m(2, 2) = theta(2) * scale_(2);
  m(3, 3) = theta(3) * scale_(3);
  m(1, 3) = m(3, 1) = theta(4) * scale_(4);
  return m;
}

void HydrodynamicModel::regressor(const BodySpeed& a, const BodySpeed& nu, Regressor& out) const {
  const int n = num_parameters();
  out.setZero(4, n);
  out(0, 0) = a(0) * scale_(0);
  out(1, 1) = a(1) * scale_(1);
  out(2, 2) = a(2) * scale_(2);
  out(3, 3) = a(3) * scale_(3);
  out(1, 4) = a(3) * scale_(4);
  out(3, 4) = a(1) * scale_(4);
  out(0, 5) = -nu(1) * nu(3) * scale_(5);
  out(1, 5) = nu(0) * nu(3) * scale_(5);
  for (std::size_t k = 0; k < kTerms.size(); ++k) {
    const int i = kInertiaParams + static_cast<int>(k);
    out(kTerms[k].dof, i) = -monomial(kTerms[k].monomial, nu) * scale_(i);
  }
}

Wrench HydrodynamicModel::velocity_wrench(const ParameterVector& theta, const BodySpeed& nu) const {
  Wrench w = Wrench::Zero();
  const double m_rb = theta(5) * scale_(5);
  w(0) = -m_rb * nu(1) * nu(3);
  w(1) = m_rb * nu(0) * nu(3);
  for (std::size_t k = 0; k < kTerms.size(); ++k) {
    const int i = kInertiaParams + static_cast<int>(k);
    w(kTerms[k].dof) -= theta(i) * scale_(i) * monomial(kTerms[k].monomial, nu);
  }
  return w;
}

Mat4 HydrodynamicModel::velocity_wrench_jacobian(const ParameterVector& theta, const BodySpeed& nu) const {
  Mat4 jacobian = Mat4::Zero();
  const double m_rb = theta(5) * scale_(5);
  jacobian(0, 1) = -m_rb * nu(3);  // -m v r
  jacobian(0, 3) = -m_rb * nu(1);
  jacobian(1, 0) = m_rb * nu(3);  // m u r
  jacobian(1, 3) = m_rb * nu(0);
  for (std::size_t k = 0; k < kTerms.size(); ++k) {
    const int i = kInertiaParams + static_cast<int>(k);
    jacobian.row(kTerms[k].dof) -= theta(i) * scale_(i) * monomial_gradient(kTerms[k].monomial, nu).transpose();
  }
  return jacobian;
}

BodySpeed HydrodynamicModel::acceleration(const Wrench& tau, const BodySpeed& nu) const {
  return mass_inverse_ * (tau - velocity_wrench(theta_, nu));
}

}  // namespace hov::vehicle
