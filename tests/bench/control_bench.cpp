// Per-call cost of the kinematics MPC step and of one whole closed-loop control step, configured
// from the paper scenarios in deploy/scenarios/ (goals: QP-MPC < 200 us, QPSO-MPC < 5 ms).
//
// BM_QpsoMpcStep / BM_QpMpcStep: one KinematicsController::step() with the kinematics section of
//   a_qpso_mpc_hybrid.yaml (QPSO, population 50 x 50 iterations) or f_qp_mpc_exact.yaml (exact
//   dense QP), on the paper's polygon reference with the current estimate [0.2 0.2 0.2] m/s. The
//   vehicle starts 0.3 m and 0.05 rad off the track; every iteration advances t by T and
//   integrates the pose kinematically with the command (eta' = J(psi) v_c + c), so the problem
//   changes as in the closed loop (heading steps at 100 s and 150 s included when enough
//   iterations run). At the end of the trajectory the run restarts from t = 0.
// BM_WholeControlStep/a, /f: one sim::ClosedLoop::step() (observer, kinematics, dynamics,
//   allocation, vehicle integration with 10 substeps) of scenario (a) or (f). Each repetition runs
//   exactly one whole scenario (Iterations = its number of steps, 2000 for 200 s at 0.1 s) so that
//   the figure is the mission average: start transient, fault at 50 s, re-allocations, heading
//   steps. If more iterations are requested the loop is re-configured outside the timed region.
//
// Counters: iterations (solver iterations per call), solver_ok (fraction of optimal QP solves),
// pos_err_m (mean |p - p_d| of the benchmark's own track, a sanity check that the problems are
// realistic), allocs (heap allocations per call, counted by the malloc interposer below; absent
// in sanitizer builds), per_step and x_realtime (whole step: CPU time per simulated step, shown
// with an SI prefix, and the real-time factor), kin_us and alloc_us (mean solve times that the
// loop itself measures), realloc (fraction of steps that re-allocated), runs (scenario runs).
#include <benchmark/benchmark.h>

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <memory>

#include "core/angles.hpp"
#include "core/types.hpp"
#include "kinematics/kinematics_controller.hpp"
#include "reference/reference.hpp"
#include "sim/closed_loop.hpp"
#include "sim/scenario.hpp"

// ---------------------------------------------------------------------------------------------
// Heap-allocation counter: every malloc family call of this thread while counting is on (Eigen's
// dynamic matrices use malloc directly, operator new goes through malloc too). Not in sanitizer
// builds, whose runtime owns malloc.
#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
#define HOV_BENCH_COUNT_ALLOCATIONS 0
#elif defined(__has_feature)
#if __has_feature(address_sanitizer) || __has_feature(thread_sanitizer)
#define HOV_BENCH_COUNT_ALLOCATIONS 0
#endif
#endif
#if !defined(HOV_BENCH_COUNT_ALLOCATIONS) && defined(__GLIBC__)
#define HOV_BENCH_COUNT_ALLOCATIONS 1
#endif
#ifndef HOV_BENCH_COUNT_ALLOCATIONS
#define HOV_BENCH_COUNT_ALLOCATIONS 0
#endif

namespace {
thread_local bool g_counting = false;
thread_local std::size_t g_allocations = 0;

/// Counts allocations while alive (nestable: restores the previous state).
class CountAllocations {
 public:
  explicit CountAllocations(bool on) : previous_(g_counting) { g_counting = on; }
  ~CountAllocations() { g_counting = previous_; }
  CountAllocations(const CountAllocations&) = delete;
  CountAllocations& operator=(const CountAllocations&) = delete;

 private:
  bool previous_;
};
}  // namespace

#if HOV_BENCH_COUNT_ALLOCATIONS
extern "C" {
void* __libc_malloc(std::size_t size);
void* __libc_calloc(std::size_t count, std::size_t size);
void* __libc_realloc(void* pointer, std::size_t size);
void* __libc_memalign(std::size_t alignment, std::size_t size);
void __libc_free(void* pointer);

void* malloc(std::size_t size) noexcept {
  if (g_counting) ++g_allocations;
  return __libc_malloc(size);
}
void* calloc(std::size_t count, std::size_t size) noexcept {
  if (g_counting) ++g_allocations;
  return __libc_calloc(count, size);
}
void* realloc(void* pointer, std::size_t size) noexcept {
  if (g_counting) ++g_allocations;
  return __libc_realloc(pointer, size);
}
void free(void* pointer) noexcept { __libc_free(pointer); }
void* aligned_alloc(std::size_t alignment, std::size_t size) noexcept {
  if (g_counting) ++g_allocations;
  return __libc_memalign(alignment, size);
}
int posix_memalign(void** out, std::size_t alignment, std::size_t size) noexcept {
  if (g_counting) ++g_allocations;
  if (alignment < sizeof(void*) || (alignment & (alignment - 1)) != 0) return 22;  // EINVAL
  void* p = __libc_memalign(alignment, size);
  if (p == nullptr) return 12;  // ENOMEM
  *out = p;
  return 0;
}
}  // extern "C"
#endif

namespace {

using hov::BodySpeed;
using hov::Pose;
using hov::Vec3;
using hov::Vec4;
namespace kin = hov::kin;
namespace ref = hov::ref;
namespace sim = hov::sim;

/// 'a': a_qpso_mpc_hybrid.yaml, 'f': f_qp_mpc_exact.yaml, 'r': recommended_a.yaml (issue 31), else
/// i_nmpc.yaml (loaded once, on first use).
const sim::Scenario& scenario(char which) {
  static const sim::Scenario a =
      sim::Scenario::load(std::filesystem::path(HOV_SOURCE_DIR) / "deploy/scenarios/a_qpso_mpc_hybrid.yaml");
  static const sim::Scenario f =
      sim::Scenario::load(std::filesystem::path(HOV_SOURCE_DIR) / "deploy/scenarios/f_qp_mpc_exact.yaml");
  static const sim::Scenario i = sim::Scenario::load(std::filesystem::path(HOV_SOURCE_DIR) / "deploy/scenarios/i_nmpc.yaml");
  static const sim::Scenario r =
      sim::Scenario::load(std::filesystem::path(HOV_SOURCE_DIR) / "deploy/scenarios/recommended_a.yaml");
  return which == 'a' ? a : which == 'f' ? f : which == 'r' ? r : i;
}

void report_allocations(benchmark::State& state, std::size_t allocations) {
#if HOV_BENCH_COUNT_ALLOCATIONS
  state.counters["allocs"] = benchmark::Counter(static_cast<double>(allocations), benchmark::Counter::kAvgIterations);
#else
  (void)state;
  (void)allocations;
#endif
}

/// The kinematics controller tracking the polygon on a kinematic vehicle (v = v_c exactly).
class TrackingProblem {
 public:
  explicit TrackingProblem(const sim::Scenario& s)
      : dt_(s.control_period), spacing_(s.preview_spacing()), end_(s.duration) {
    controller_.configure(s.kinematics, dt_);
    reference_.configure(s.reference);
    restart();
  }

  void restart() {
    t_ = 0.0;
    const ref::ReferencePoint start = reference_.at(t_);
    pose_ = start.pose + kOffset;
    // Start near steady state: v_c(k-1) = v_d,0 = J(psi_d)^-1 (eta_d' - c).
    Vec4 current;
    current << kCurrent, 0.0;
    controller_.reset(hov::kinematic_jacobian(start.pose(3)).transpose() * (start.pose_rate - current));
  }

  /// One control period: preview, MPC step, kinematic integration.
  const kin::KinematicsOutput& step() {
    reference_.preview(t_, spacing_, controller_.preview_points_needed(), preview_);
    kin::KinematicsInput input;
    input.pose = pose_;
    input.current_estimate = kCurrent;
    input.preview = &preview_;
    const kin::KinematicsOutput& out = controller_.step(input);
    position_error_ = (pose_.head<3>() - preview_.points[0].pose.head<3>()).norm();
    Vec4 current;
    current << kCurrent, 0.0;
    pose_ += dt_ * (hov::kinematic_jacobian(pose_(3)) * out.speed_command + current);
    pose_(3) = hov::wrap_angle(pose_(3));
    t_ += dt_;
    if (t_ >= end_ - 0.5 * dt_) restart();
    return out;
  }

  double position_error() const { return position_error_; }

 private:
  static inline const Vec3 kCurrent{0.2, 0.2, 0.2};
  static inline const Pose kOffset{0.3, 0.0, 0.0, 0.05};

  kin::KinematicsController controller_;
  ref::ReferenceGenerator reference_;
  ref::ReferencePreview preview_;
  double dt_, spacing_, end_;
  double t_ = 0.0;
  Pose pose_ = Pose::Zero();
  double position_error_ = 0.0;
};

void run_mpc_step(benchmark::State& state, char which) {
  const auto problem = std::make_unique<TrackingProblem>(scenario(which));
  double iterations = 0.0, ok = 0.0, error = 0.0, calls = 0.0;
  std::size_t allocations = 0;
  {
    const std::size_t before = g_allocations;
    CountAllocations counting(true);
    for (auto _ : state) {
      const kin::KinematicsOutput& out = problem->step();
      benchmark::DoNotOptimize(out.speed_command.data());
      benchmark::ClobberMemory();
      iterations += out.iterations;
      ok += out.solver_ok ? 1.0 : 0.0;
      error += problem->position_error();
      calls += 1.0;
    }
    allocations = g_allocations - before;
  }
  if (calls > 0) {
    state.counters["iterations"] = iterations / calls;
    state.counters["solver_ok"] = ok / calls;
    state.counters["pos_err_m"] = error / calls;
  }
  report_allocations(state, allocations);
}

void BM_QpsoMpcStep(benchmark::State& state) { run_mpc_step(state, 'a'); }
void BM_QpMpcStep(benchmark::State& state) { run_mpc_step(state, 'f'); }
// The recommended controller's MPC (issue 31): exact QP, 20 steps of 0.5 s, 80 increments.
void BM_RecommendedMpcStep(benchmark::State& state) { run_mpc_step(state, 'r'); }
BENCHMARK(BM_QpsoMpcStep)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_QpMpcStep)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_RecommendedMpcStep)->Unit(benchmark::kMicrosecond);

void BM_WholeControlStep(benchmark::State& state, char which) {
  const sim::Scenario& s = scenario(which);
  const auto loop = std::make_unique<sim::ClosedLoop>();
  loop->configure(s);
  double steps = 0.0, kinematics = 0.0, allocation = 0.0, reallocated = 0.0, runs = 1.0;
  std::size_t allocations = 0;
  {
    const std::size_t before = g_allocations;
    CountAllocations counting(true);
    for (auto _ : state) {
      if (loop->done()) {
        state.PauseTiming();
        {
          CountAllocations off(false);
          loop->configure(s);
        }
        runs += 1.0;
        state.ResumeTiming();
      }
      const sim::StepRecord& r = loop->step();
      benchmark::DoNotOptimize(r.thrust.data());
      benchmark::ClobberMemory();
      kinematics += r.kinematics_seconds;
      allocation += r.allocation_seconds;
      reallocated += r.reallocated ? 1.0 : 0.0;
      steps += 1.0;
    }
    allocations = g_allocations - before;
  }
  using benchmark::Counter;
  // Rates divide by the timed (unpaused) CPU seconds. per_step: seconds per simulated step (the
  // console shows it with an SI prefix, e.g. 42.7us = 42700 ns); x_realtime: simulated seconds per
  // second.
  state.counters["per_step"] = Counter(steps, Counter::kIsRate | Counter::kInvert);
  state.counters["x_realtime"] = Counter(steps * s.control_period, Counter::kIsRate);
  if (steps > 0) {
    state.counters["kin_us"] = 1e6 * kinematics / steps;
    state.counters["alloc_us"] = 1e6 * allocation / steps;
    state.counters["realloc"] = reallocated / steps;
  }
  state.counters["runs"] = runs;
  report_allocations(state, allocations);
}

// One repetition = one whole run of (a) or (f): 200 s at T = 0.1 s. Kept a literal so that the
// scenarios are not parsed during static initialisation; a different scenario length only changes
// how many runs one repetition spans (see the runs counter).
constexpr int kStepsPerRun = 2000;
BENCHMARK_CAPTURE(BM_WholeControlStep, a, 'a')->Iterations(kStepsPerRun)->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_WholeControlStep, f, 'f')->Iterations(kStepsPerRun)->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_WholeControlStep, recommended, 'r')->Iterations(kStepsPerRun)->Unit(benchmark::kMicrosecond);

}  // namespace

// One NMPC step (common/nmpc: RK4 prediction and sensitivities over Np = 10, condensing, one dense
// QP of 60 thrusts with 120 bounds per SQP iteration) inside the closed loop of scenario i_nmpc,
// the fault at 50 s included: each benchmark iteration is one step; the step times of the whole
// run give the median and the maximum (goal, issue 14: median < 1 ms, max < 5 ms).
void BM_NmpcStep(benchmark::State& state) {
  sim::Scenario s = scenario('i');
  s.nmpc.sqp_iterations = static_cast<int>(state.range(0));
  const auto loop = std::make_unique<sim::ClosedLoop>();
  loop->configure(s);
  std::vector<double> seconds;
  seconds.reserve(kStepsPerRun);
  double sqp = 0.0;
  for (auto _ : state) {
    if (loop->done()) {
      state.PauseTiming();
      loop->configure(s);
      state.ResumeTiming();
    }
    const sim::StepRecord& r = loop->step();
    benchmark::DoNotOptimize(r.thrust.data());
    seconds.push_back(r.kinematics_seconds);
    sqp += r.kinematics_iterations;
  }
  std::sort(seconds.begin(), seconds.end());
  if (!seconds.empty()) {
    state.counters["nmpc_p50_us"] = 1e6 * seconds[seconds.size() / 2];
    state.counters["nmpc_p99_us"] = 1e6 * seconds[std::min(seconds.size() - 1, seconds.size() * 99 / 100)];
    state.counters["nmpc_max_us"] = 1e6 * seconds.back();
    state.counters["sqp_iters"] = sqp / static_cast<double>(seconds.size());
  }
}
BENCHMARK(BM_NmpcStep)->Arg(1)->Arg(3)->Iterations(kStepsPerRun)->Unit(benchmark::kMicrosecond);
