#include "vehicle/model_error.hpp"

#include "core/random.hpp"

namespace hov::vehicle {

bool ModelError::exact() const {
  return !random() && mass == 1.0 && added_mass == 1.0 && damping == Vec4::Ones();
}

ModelError::Factors ModelError::factors(std::uint64_t seed) const {
  Random random(seed);
  auto draw = [&](double half_width) { return 1.0 + half_width * (2.0 * random.uniform() - 1.0); };
  // Always six draws in this order, so a bound of 0 on one group leaves the others' draws alone.
  Factors f;
  f.mass = mass * draw(random_mass);
  f.added_mass = added_mass * draw(random_added_mass);
  for (int d = 0; d < 4; ++d) f.damping(d) = damping(d) * draw(random_damping);
  return f;
}

VehicleParams ModelError::apply(const VehicleParams& truth, std::uint64_t seed) const {
  if (exact()) return truth;
  const Factors f = factors(seed);
  VehicleParams nominal = truth;
  nominal.mass *= f.mass;
  nominal.yaw_inertia = f.mass * (truth.yaw_inertia > 0.0 ? truth.yaw_inertia : truth.box_yaw_inertia());
  for (double* added : {&nominal.X_udot, &nominal.Y_vdot, &nominal.Y_rdot, &nominal.Z_wdot, &nominal.N_vdot,
                        &nominal.N_rdot}) {
    *added *= f.added_mass;
  }
  const auto& terms = hydro_terms();
  for (std::size_t k = 0; k < terms.size(); ++k) nominal.velocity_coefficients[k] *= f.damping(terms[k].dof);
  return nominal;
}

ModelError ModelError::from_yaml(const ConfigNode& node) {
  if (node.is_scalar()) {
    if (node.as_string() != "exact") node.fail("", "expected 'exact' or a mapping {mass, added_mass, damping, random}");
    return exact_model();
  }
  if (!node.is_map()) node.fail("", "expected 'exact' or a mapping {mass, added_mass, damping, random}");
  ModelError e;
  e.mass = node.get_double("mass", e.mass, kMinModelFactor, kMaxModelFactor);
  e.added_mass = node.get_double("added_mass", e.added_mass, kMinModelFactor, kMaxModelFactor);
  const auto damping = node.get_doubles("damping", {1.0, 1.0, 1.0, 1.0}, 4, kMinModelFactor, kMaxModelFactor);
  for (int d = 0; d < 4; ++d) e.damping(d) = damping[static_cast<std::size_t>(d)];
  if (auto random = node.optional_child("random")) {
    if (!random->is_map()) random->fail("", "expected a mapping {mass, added_mass, damping} of half-widths");
    e.random_mass = random->get_double("mass", e.random_mass, 0.0, kMaxRandomModelError);
    e.random_added_mass = random->get_double("added_mass", e.random_added_mass, 0.0, kMaxRandomModelError);
    e.random_damping = random->get_double("damping", e.random_damping, 0.0, kMaxRandomModelError);
    random->finish();
  }
  node.finish();
  return e;
}

}  // namespace hov::vehicle
