// Per-call cost of the thrust allocation methods on the default six-thruster geometry with the
// paper's fault W = diag(0.6 0.6 1 1 1 1) and a saturating demand (the pseudo-inverse exceeds
// |T| = 1 while a redistribution fits). Goals: exact < 10 us, QPSO < 1 ms. The counters report
// ||T_p||_inf, ||T||_inf, the delivered fraction and the solver iterations of the last call.
#include <benchmark/benchmark.h>

#include <filesystem>

#include "allocation/allocator.hpp"
#include "allocation/thruster_geometry.hpp"
#include "core/random.hpp"

namespace {

using hov::ThrusterVector;
using hov::alloc::AllocationResult;
using hov::alloc::Allocator;
using hov::alloc::AllocatorParams;
using hov::alloc::Method;
using hov::alloc::ThrusterConfiguration;
using hov::alloc::WrenchVector;

const ThrusterConfiguration& config() {
  static const ThrusterConfiguration cfg = ThrusterConfiguration::load(
      std::filesystem::path(HOV_SOURCE_DIR) / "deploy/vehicles/thrusters_default.yaml");
  return cfg;
}

ThrusterVector paper_fault() {
  ThrusterVector w(6);
  w << 0.6, 0.6, 1, 1, 1, 1;
  return w;
}

/// The most saturating of 20000 seeded reachable demands B_e T (|T_i| < 0.95): the weighted
/// pseudo-inverse exceeds 1 while the re-allocation fits. Searched rather than written down so
/// that it stays saturating when the file's max thrusts are retuned.
WrenchVector saturating_demand() {
  static const WrenchVector tau = [] {
    Allocator raw;
    AllocatorParams params;
    params.method = Method::kPseudoInverse;
    raw.configure(config().normalised, params);
    raw.set_efficiency(paper_fault());
    hov::Random rng(2);
    WrenchVector best;
    double best_norm = -1.0;
    for (int trial = 0; trial < 20000; ++trial) {
      ThrusterVector t(6);
      for (int i = 0; i < 6; ++i) t(i) = rng.uniform(-0.95, 0.95);
      const WrenchVector demand = config().normalised * paper_fault().asDiagonal() * t;
      const double norm = raw.allocate(demand).thrust_inf_norm;
      if (norm > best_norm) {
        best_norm = norm;
        best = demand;
      }
    }
    return best;
  }();
  return tau;
}

void run_allocate(benchmark::State& state, Method method) {
  Allocator alloc;
  AllocatorParams params;
  params.method = method;
  alloc.configure(config().normalised, params);
  alloc.set_efficiency(paper_fault());
  const WrenchVector tau = saturating_demand();
  AllocationResult r;
  for (auto _ : state) {
    r = alloc.allocate(tau);
    benchmark::DoNotOptimize(r.thrust.data());
    benchmark::ClobberMemory();
  }
  state.counters["pinv_inf"] = r.pinv_inf_norm;
  state.counters["thrust_inf"] = r.thrust_inf_norm;
  state.counters["alpha"] = r.delivered_fraction;
  state.counters["iters"] = r.iterations;
}

void BM_PseudoInverse(benchmark::State& s) { run_allocate(s, Method::kPseudoInverse); }
void BM_PseudoInverseScale(benchmark::State& s) { run_allocate(s, Method::kPseudoInverseScale); }
void BM_Exact(benchmark::State& s) { run_allocate(s, Method::kExact); }
void BM_Qpso(benchmark::State& s) { run_allocate(s, Method::kQpso); }
void BM_HybridExact(benchmark::State& s) { run_allocate(s, Method::kHybridExact); }
void BM_HybridQpso(benchmark::State& s) { run_allocate(s, Method::kHybridQpso); }

// A fault-state change: pseudo-inverse and null space from the SVD of B_bar W.
void BM_SetEfficiency(benchmark::State& state) {
  Allocator alloc;
  alloc.configure(config().normalised, AllocatorParams{});
  const ThrusterVector w = paper_fault();
  for (auto _ : state) {
    alloc.set_efficiency(w);
    benchmark::DoNotOptimize(alloc.pseudo_inverse().data());
    benchmark::ClobberMemory();
  }
}

BENCHMARK(BM_PseudoInverse);
BENCHMARK(BM_PseudoInverseScale);
BENCHMARK(BM_Exact);
BENCHMARK(BM_Qpso)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_HybridExact);
BENCHMARK(BM_HybridQpso)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_SetEfficiency);

}  // namespace
