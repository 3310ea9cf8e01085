// Per-step cost of the thruster fault detector (common/fdi/thruster_diagnosis.hpp) on the default
// six-thruster vehicle: one ThrusterDiagnoser::step (the regression's information update, the
// LDLT factorisation, the box-constrained QP, the standard errors and the decision), fed the
// recorded periods of scenario (a) around the paper's fault (40 s to 70 s, so that the QP's box is
// active on the faulty thrusters). Goal (issue 17): median < 20 us.
#include <benchmark/benchmark.h>

#include <string>
#include <vector>

#include "fdi/thruster_diagnosis.hpp"
#include "sim/closed_loop.hpp"

namespace {

using namespace hov;

struct Recorded {
  sim::Scenario scenario;
  std::vector<fdi::DiagnosisInput> periods;
};

const Recorded& recorded() {
  static const Recorded r = [] {
    Recorded out;
    out.scenario = sim::Scenario::load(std::string(HOV_SOURCE_DIR) + "/deploy/scenarios/k_silent_fault_undetected.yaml");
    sim::ClosedLoop loop;
    loop.configure(out.scenario);
    const sim::StepRecord& first = loop.step();
    BodySpeed before = first.speed_through_water;
    ThrusterVector thrust = first.thrust;
    for (int k = 1; k < 700; ++k) {
      const sim::StepRecord& record = loop.step();
      if (k >= 400) {
        fdi::DiagnosisInput input;
        input.speed_before = before;
        input.speed_after = record.speed_through_water;
        input.thrust = thrust;
        out.periods.push_back(input);
      }
      before = record.speed_through_water;
      thrust = record.thrust;
    }
    return out;
  }();
  return r;
}

void BM_DiagnosisStep(benchmark::State& state) {
  const Recorded& r = recorded();
  fdi::ThrusterDiagnoser diagnoser;
  diagnoser.configure({}, r.scenario.detector_vehicle(), r.scenario.thrusters.effectiveness, r.scenario.control_period);
  std::size_t k = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(diagnoser.step(r.periods[k]));
    if (++k == r.periods.size()) k = 0;  // the estimate goes on from where it is: a long run's steady state
  }
  state.counters["faulty_thrusters"] = [&] {
    int faulty = 0;
    for (int i = 0; i < diagnoser.num_thrusters(); ++i) faulty += diagnoser.thruster(i).verdict == fdi::ThrusterVerdict::faulty;
    return static_cast<double>(faulty);
  }();
}
BENCHMARK(BM_DiagnosisStep)->Unit(benchmark::kMicrosecond);

}  // namespace
