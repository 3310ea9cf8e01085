#pragma once
// A recording of the stack (hov_record) or of hov_scenario --mcap as a run's time series: the
// samples of the seven step topics joined by header.source_sequence (mw::StepSamples, as the
// monitor joins them) into the columns of the scenario CSV (sim::step_columns). A step needs its
// state and its reference; a missing other sample is NaN (a gap in the figure). Safety stops are
// not commands and are left out; samples that do not decode or fail the monitor's checks are
// refused and counted. A recording cut short is read
// to its last complete record and marked truncated; a corrupted one throws McapError naming the
// file and offset.
#include <filesystem>
#include <string>

#include "study/series.hpp"

namespace hov::report {

study::Series read_mcap_series(const std::filesystem::path& path, const std::string& label, int* refused = nullptr);

}  // namespace hov::report
