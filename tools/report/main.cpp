// hov_report: the paper's figures and a report page from a batch (hov_batch) and/or recordings.
//
//   hov_report study/                       # study/report/index.html from the batch in study/
//   hov_report study/ --run a=run.mcap      # run a's figures from a recording of the stack
//   hov_report --study deploy/study/paper.yaml --run a=a.csv --run b=b.csv --out r/  # no batch
//
// Reads: <batch>/runs.jsonl, <batch>/study.txt (the study file), each run's series (the CSV of its
// first seed, or the file given with --run: a hov_scenario/hov_monitor CSV or an MCAP recording).
// Writes into --out: <id>.svg, <id>.gp, data/<id>/<run>.dat for every figure of the study,
// index.html, results.md (the tables of docs/RESULTS.md; --update-doc writes them into a file).
// Exit status: 0 ok, 1 bad input, 2 the report was written but something is missing (a figure
// not drawn, a run failed or cut short: the page says what).
#include <CLI/CLI.hpp>

#include <chrono>
#include <ctime>
#include <fstream>
#include <iostream>

#include "mcap_series.hpp"
#include "record/mcap_reader.hpp"
#include "report.hpp"

namespace fs = std::filesystem;
using namespace hov;

namespace {

bool is_mcap(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  char magic[8] = {};
  in.read(magic, sizeof magic);
  return in.gcount() == 8 && std::string(magic, 8) == std::string("\x89MCAP0\r\n", 8);
}

study::Series read_series(const fs::path& path, const std::string& label, std::vector<std::string>& notes) {
  if (is_mcap(path)) {
    int refused = 0;
    study::Series series = report::read_mcap_series(path, label, &refused);
    if (refused > 0) {
      notes.push_back(std::to_string(refused) + " samples of " + path.string() + " refused (do not decode, or out of range)");
    }
    return series;
  }
  return study::read_csv_series(path, label);
}

std::string today() {
  const std::time_t now = std::time(nullptr);
  char text[32];
  std::strftime(text, sizeof text, "%Y-%m-%d %H:%M UTC", std::gmtime(&now));
  return text;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"Draw the paper's figures and write a report page (index.html) from a batch and/or recordings."};
  std::string batch, study_path, out, update_doc;
  std::vector<std::string> run_files;
  app.add_option("batch", batch, "Batch folder written by hov_batch (runs.jsonl, series/)");
  app.add_option("--study", study_path, "Study file (default: the one the batch was made from)");
  app.add_option("--run", run_files, "LABEL=FILE: run LABEL's time series from FILE (CSV or MCAP), repeatable");
  app.add_option("--out,-o", out, "Report folder (default: <batch>/report)");
  app.add_option("--update-doc", update_doc, "Write the tables into this file's <!-- study:begin/end --> block");
  CLI11_PARSE(app, argc, argv);

  study::Study study;
  std::vector<study::RunRecord> records;
  std::vector<std::string> notices;
  try {
    if (batch.empty() && study_path.empty()) throw std::runtime_error("give a batch folder, or --study with --run files");
    if (!batch.empty()) {
      if (!fs::is_directory(batch)) throw std::runtime_error(batch + ": not a folder (a batch folder from hov_batch)");
      if (study_path.empty()) {
        std::ifstream about(fs::path(batch) / "study.txt");
        std::getline(about, study_path);
        if (study_path.empty() || study_path == "-") {
          throw std::runtime_error(batch + "/study.txt: no study file recorded (a batch of scenario files): give --study");
        }
      }
      int torn = 0;
      records = study::read_records(fs::path(batch) / "runs.jsonl", &torn);
      if (records.empty()) notices.push_back(batch + "/runs.jsonl: no finished run");
      if (torn) notices.push_back(batch + "/runs.jsonl: the last record is torn (the batch was stopped): left out");
    }
    study = study::Study::load(study_path);
    if (out.empty()) out = batch.empty() ? std::string("report") : (fs::path(batch) / "report").string();
  } catch (const std::exception& e) {
    std::cerr << "error: " << e.what() << "\n";
    return 1;
  }

  // The runs: scenario as run and the series of the first seed (or the file given for it).
  std::map<std::string, fs::path> given;
  for (const std::string& entry : run_files) {
    const auto eq = entry.find('=');
    if (eq == std::string::npos || eq == 0) {
      std::cerr << "error: --run " << entry << ": expected LABEL=FILE\n";
      return 1;
    }
    const std::string label = entry.substr(0, eq);
    if (!study.find(label)) {
      std::cerr << "error: --run " << entry << ": the study has no run labelled " << label << "\n";
      return 1;
    }
    given[label] = entry.substr(eq + 1);
  }
  std::vector<report::RunData> runs;
  bool incomplete = false;
  for (const study::RunSpec& spec : study.runs) {
    report::RunData run;
    run.label = spec.label;
    const study::RunRecord* first = nullptr;
    int failed = 0;
    for (const study::RunRecord& r : records) {
      if (r.label != spec.label) continue;
      if (!r.ok) ++failed;
      if (r.ok && (!first || r.seed < first->seed)) first = &r;
    }
    if (failed) {
      run.notes.push_back(std::to_string(failed) + " run(s) failed (see the table of this run)");
      incomplete = true;
    }
    try {
      run.scenario = spec.load(first ? first->seed : 1);
    } catch (const std::exception& e) {
      run.notes.push_back(std::string("scenario: ") + e.what());
    }
    fs::path series_file;
    if (given.count(spec.label)) {
      series_file = given[spec.label];
    } else if (first && !first->series.empty()) {
      series_file = fs::path(batch) / first->series;
      run.series_seed = first->seed;
    }
    if (!series_file.empty()) {
      try {
        run.series = read_series(series_file, spec.label, run.notes);
        run.notes.push_back("time series: " + series_file.string() + " (" + std::to_string(run.series->size()) + " steps)");
        if (run.cut_short()) {
          const int expected = run.scenario ? run.scenario->total_steps() : 0;
          run.notes.push_back("cut short: " + std::to_string(run.series->size()) + " of " + std::to_string(expected) +
                              " steps" + (run.series->truncated ? " (the file ends inside a record)" : "") +
                              "; the figures show what it holds");
          incomplete = true;
        }
      } catch (const std::exception& e) {
        run.notes.push_back(std::string("time series not read: ") + e.what());
        incomplete = true;
      }
    }
    runs.push_back(std::move(run));
  }

  std::error_code ec;
  fs::create_directories(out, ec);
  if (ec) {
    std::cerr << "error: " << out << ": " << ec.message() << "\n";
    return 1;
  }
  const study::Aggregate aggregate = study::aggregate(study, records);
  report::Page page;
  page.title = "HOV fault-tolerant tracking: " + study.name + " study";
  page.source = "Generated " + today() + " by hov_report from " + (batch.empty() ? std::string("recordings") : "the batch " + fs::absolute(batch).string()) +
                " (study " + fs::absolute(study_path).string() + ", " + std::to_string(records.size()) + " runs).";
  auto shown = [](const std::string& path) {  // relative to the working folder when inside it
    const fs::path relative = fs::relative(fs::absolute(path), fs::current_path());
    return relative.empty() || relative.native().rfind("..", 0) == 0 ? fs::absolute(path).string() : relative.string();
  };
  page.markdown_source = "Generated " + today() + " by `hov_report` from " +
                         (batch.empty() ? std::string("recordings") : "the batch `" + shown(batch) + "`") + " (study `" +
                         shown(study_path) + "`, " + std::to_string(records.size()) + " runs).";
  page.study = &study;
  page.records = &records;
  page.aggregate = &aggregate;
  page.runs = &runs;
  page.notices = notices;
  for (const study::FigureSpec& spec : study.figures) {
    std::vector<const report::RunData*> figure_runs;
    for (const std::string& label : spec.runs) {
      for (const report::RunData& run : runs) {
        if (run.label == label) figure_runs.push_back(&run);
      }
    }
    report::Figure figure = report::draw(spec, figure_runs, records, out);
    if (figure.image.empty()) {
      incomplete = true;
      page.notices.push_back("figure " + spec.id + " not drawn: " +
                             (figure.notes.empty() ? std::string("no data") : figure.notes.front()));
    }
    std::printf("%s %s\n", figure.image.empty() ? "not drawn:" : "figure:   ", spec.id.c_str());
    page.figures.push_back(std::move(figure));
  }
  for (const study::ClaimSpec& claim : study.claims) page.claims.emplace_back(claim, study::evaluate(claim, aggregate));

  try {
    const fs::path index = fs::path(out) / "index.html";
    std::ofstream html(index);
    html << report::html(page);
    if (!html) throw std::runtime_error(index.string() + ": write failed");
    const std::string markdown = report::results_markdown(page);
    std::ofstream md(fs::path(out) / "results.md");
    md << markdown;
    if (!update_doc.empty()) report::update_document(update_doc, markdown);
    int holds = 0, decided = 0;
    for (const auto& [claim, result] : page.claims) {
      decided += result.decided ? 1 : 0;
      holds += result.holds ? 1 : 0;
    }
    std::printf("claims: %d of %zu hold (%d decided)\nreport: %s\n", holds, page.claims.size(), decided,
                fs::absolute(index).string().c_str());
    if (!update_doc.empty()) std::printf("tables written into %s\n", update_doc.c_str());
  } catch (const std::exception& e) {
    std::cerr << "error: " << e.what() << "\n";
    return 1;
  }
  return incomplete ? 2 : 0;
}
