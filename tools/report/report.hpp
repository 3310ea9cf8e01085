#pragma once
// hov_report's parts: the runs it draws (time series from a batch, a CSV or a recording), the
// figures (gnuplot scripts and their data, one folder), and the page (index.html, results.md).
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "sim/scenario.hpp"
#include "study/batch.hpp"
#include "study/claims.hpp"
#include "study/series.hpp"
#include "study/study.hpp"

namespace hov::report {

/// One run of the study as the report sees it.
struct RunData {
  std::string label;
  std::optional<sim::Scenario> scenario;  ///< as run (first seed), for limits, fault time, length
  std::optional<study::Series> series;
  std::uint64_t series_seed = 0;
  /// Said on the page: where the series comes from, or why there is none, or that it is cut short.
  std::vector<std::string> notes;
  std::string legend() const;  ///< "a: a_qpso_mpc_hybrid" (label and scenario name)
  bool cut_short() const;
};

struct Figure {
  study::FigureSpec spec;
  std::filesystem::path image;  ///< relative to the report folder; empty when not drawn
  std::vector<std::string> notes;
};

/// Writes <out>/data/<id>/<label>.dat (the columns drawn, %.17g), <out>/<id>.gp and, by running
/// gnuplot, <out>/<id>.svg. Never throws for one figure: what went wrong is in its notes.
Figure draw(const study::FigureSpec& spec, const std::vector<const RunData*>& runs,
            const std::vector<study::RunRecord>& records, const std::filesystem::path& out);

struct Page {
  std::string title;
  std::string source;  ///< the batch folder and the study file
  std::string markdown_source;  ///< the same for results.md, with paths relative to the working folder
  std::filesystem::path repository;  ///< for the explanation links (docs/RESULTS.md)
  const study::Study* study = nullptr;
  const std::vector<study::RunRecord>* records = nullptr;
  const study::Aggregate* aggregate = nullptr;
  std::vector<std::pair<study::ClaimSpec, study::ClaimResult>> claims;
  std::vector<Figure> figures;
  const std::vector<RunData>* runs = nullptr;
  std::vector<std::string> notices;
};

/// index.html: no script, no network; images are the SVG files next to it.
std::string html(const Page& page);
/// The tables of docs/RESULTS.md (batch statistics, comparisons, claims) as Markdown.
std::string results_markdown(const Page& page);
/// Replaces the text between "<!-- study:begin -->" and "<!-- study:end -->" in `doc` with
/// `markdown`; throws std::runtime_error naming the file if the markers are missing.
void update_document(const std::filesystem::path& doc, const std::string& markdown);

}  // namespace hov::report
