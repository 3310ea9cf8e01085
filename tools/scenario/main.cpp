// hov_scenario: runs a scenario file in one process, in lockstep, faster than real time, and prints
// the metrics table of docs/SCENARIOS.md. Exit status: 0 ok, 1 bad input, 2 run failed.
#include <CLI/CLI.hpp>
#include <chrono>
#include <cstdio>
#include <iostream>
#include <memory>
#include <unistd.h>

#include "core/config.hpp"
#include "sim/closed_loop.hpp"
#include "mcap_run.hpp"
#include "sim/csv_writer.hpp"

int main(int argc, char** argv) {
  CLI::App app{"Run an HOV fault-tolerant tracking scenario in one process (lockstep) and print its metrics."};
  std::string scenario_path, csv_path, mcap_path;
  bool progress = isatty(STDERR_FILENO) != 0;
  bool no_progress = false, force_progress = false;
  app.add_option("scenario", scenario_path, "Scenario file (YAML), e.g. deploy/scenarios/a_qpso_mpc_hybrid.yaml")
      ->required();
  app.add_option("--csv", csv_path, "Write the time series (one row per control step) to this CSV file");
  double duration = 0.0;
  app.add_option("--duration", duration, "Run this many seconds instead of the scenario's duration")->check(CLI::Range(1e-3, 1e7));
  app.add_option("--mcap", mcap_path, "Write the run as the distributed stack's MCAP recording (hov_bag info/play read it)");
  app.add_flag("--progress", force_progress, "Show a progress bar even when stderr is not a terminal");
  app.add_flag("--no-progress", no_progress, "Never show the progress bar");
  CLI11_PARSE(app, argc, argv);
  if (no_progress) progress = false;
  if (force_progress) progress = true;

  hov::sim::Scenario scenario;
  hov::sim::ClosedLoop loop;
  try {
    scenario = hov::sim::Scenario::load(scenario_path);
    if (duration > 0.0) scenario.duration = std::max(duration, scenario.control_period);
    loop.configure(scenario);
  } catch (const hov::ConfigError& e) {
    std::cerr << "error: " << e.what() << "\n";
    return 1;
  } catch (const std::exception& e) {
    std::cerr << "error: " << scenario_path << ": " << e.what() << "\n";
    return 1;
  }

  std::unique_ptr<hov::sim::CsvWriter> csv;
  std::unique_ptr<hov::sim::McapRun> mcap;
  try {
    if (!csv_path.empty()) csv = std::make_unique<hov::sim::CsvWriter>(csv_path, scenario.thrusters.size());
    if (!mcap_path.empty()) mcap = std::make_unique<hov::sim::McapRun>(mcap_path, scenario.thrusters.size());
  } catch (const std::exception& e) {
    std::cerr << "error: " << e.what() << "\n";
    return 1;
  }

  hov::sim::MetricsAccumulator metrics(scenario);
  const int total = loop.total_steps();
  int last_percent = -1;
  const auto start = std::chrono::steady_clock::now();
  try {
    while (!loop.done()) {
      const hov::sim::StepRecord& record = loop.step();
      metrics.add(record);
      if (csv) csv->write(record);
      if (mcap) mcap->write(record, loop);
      if (progress) {
        const int percent = static_cast<int>(100.0 * loop.steps_done() / total);
        if (percent != last_percent) {
          last_percent = percent;
          const int filled = percent / 4;
          std::fprintf(stderr, "\r[%-25.*s] %3d%%  t = %7.1f s", filled, "#########################", percent,
                       record.time);
          std::fflush(stderr);
        }
      }
    }
    if (csv) csv->close();
    if (mcap) mcap->close();
  } catch (const std::exception& e) {
    std::cerr << "\nerror: run failed: " << e.what() << "\n";
    return 2;
  }
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  if (progress) std::fprintf(stderr, "\r%60s\r", "");
  if (loop.diverged()) {
    std::cerr << "error: " << scenario_path << ": the vehicle's state became non-finite in step " << loop.diverged_step()
              << " (t = " << loop.diverged_step() * scenario.control_period
              << " s): the model cannot integrate these parameters; no metrics\n";
    return 2;
  }
  std::cout << hov::sim::format_metrics(scenario, metrics.finish());
  std::printf("\n%d steps (%.1f s simulated) in %.2f s wall clock, %.0fx real time\n", total, scenario.duration, wall,
              scenario.duration / wall);
  if (csv) std::printf("time series: %s\n", csv_path.c_str());
  if (mcap) std::printf("recording: %s\n", mcap_path.c_str());
  return 0;
}
