// The report page (index.html: static, no script, no network) and the Markdown tables of
// docs/RESULTS.md.
#include <algorithm>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "report.hpp"

namespace hov::report {

namespace fs = std::filesystem;

namespace {

std::string escape(const std::string& text) {
  std::string out;
  for (char c : text) {
    switch (c) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += "&quot;"; break;
      default: out += c;
    }
  }
  return out;
}

std::string fixed(double v, int digits = 4) {
  char text[48];
  std::snprintf(text, sizeof text, "%.*f", digits, v);
  return text;
}

/// The metrics shown per run and in the statistics: the error summaries, the last settle window,
/// the thrust and the constraint counts.
std::vector<std::string> key_metrics(const study::Aggregate::Row& row) {
  std::vector<std::string> names;
  std::string last_window;
  for (const auto& [named, summary] : row.metrics) {
    if (named.name.rfind("window_", 0) == 0 && named.name.find(".rms_position") != std::string::npos) {
      last_window = named.name;
    }
  }
  for (const char* name : {"whole.rms_position", "before_fault.rms_position", "after_fault.rms_position",
                           "after_fault.max_position"}) {
    names.push_back(name);
  }
  if (!last_window.empty()) names.push_back(last_window);
  for (const char* name : {"max_thrust", "time_thrust_above_one", "commanded_speed_violations",
                           "vehicle_speed_change_violations", "reallocations_within_limits", "demands_beyond_capacity",
                           "events.1.settle_time", "path_distance.max"}) {
    names.push_back(name);
  }
  return names;
}

std::string link_of(const Page& page, const std::string& explanation) {
  if (explanation.empty()) return "";
  if (explanation.rfind("http", 0) == 0) return explanation;
  const auto hash = explanation.find('#');
  const std::string file = explanation.substr(0, hash);
  const std::string anchor = hash == std::string::npos ? "" : explanation.substr(hash);
  fs::path base = page.study && !page.study->file.empty() ? fs::path(page.study->file).parent_path() : page.repository;
  return "file://" + fs::weakly_canonical(base / file).string() + anchor;
}

const char* holds_class(const study::ClaimResult& r) { return !r.decided ? "undecided" : r.holds ? "yes" : "no"; }
const char* holds_text(const study::ClaimResult& r) {
  return !r.decided ? "not decided" : r.holds ? "holds" : "does not hold";
}

std::string summary_cell(const study::Summary& s) {
  if (s.n == 0) return "-";
  if (!s.interval_defined) return fixed(s.mean);
  return fixed(s.mean) + " &plusmn; " + fixed(s.stddev) + "<br><small>[" + fixed(s.ci95_low) + ", " + fixed(s.ci95_high) +
         "]</small>";
}

}  // namespace

std::string html(const Page& page) {
  std::ostringstream o;
  o << "<!doctype html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><title>" << escape(page.title)
    << "</title>\n<style>\n"
       "body{font-family:sans-serif;max-width:1100px;margin:1em auto;padding:0 1em;color:#222}\n"
       "table{border-collapse:collapse;margin:0.5em 0 1.5em;font-size:0.9em}\n"
       "th,td{border:1px solid #bbb;padding:3px 6px;vertical-align:top;text-align:left}\n"
       "th{background:#eee}td.num{text-align:right;font-variant-numeric:tabular-nums}\n"
       "td.yes{background:#d9f2d9}td.no{background:#f8d7d7}td.undecided{background:#eee}\n"
       ".notice{background:#fff3cd;border:1px solid #e0c060;padding:0.5em;margin:0.5em 0}\n"
       "figure{margin:1.5em 0;border-top:1px solid #ddd;padding-top:0.5em}figure img{width:100%;max-width:960px}\n"
       "figcaption{font-size:0.95em}small{color:#555}.wide{overflow-x:auto;max-width:100%}\n"
       "</style></head><body>\n";
  o << "<h1>" << escape(page.title) << "</h1>\n<p>" << escape(page.source) << "</p>\n";
  for (const std::string& notice : page.notices) o << "<div class=\"notice\">" << escape(notice) << "</div>\n";
  o << "<p><a href=\"#claims\">The paper's claims</a> &middot; <a href=\"#figures\">Figures</a> &middot; "
       "<a href=\"#statistics\">Batch statistics</a> &middot; <a href=\"#comparisons\">Paired comparisons</a> &middot; "
       "<a href=\"#runs\">Each run</a></p>\n";

  o << "<h2 id=\"claims\">The paper's claims</h2>\n<table class=\"claims\"><tr><th>claim (the paper)</th><th>where</th>"
       "<th>measured</th><th>holds</th><th>explanation</th></tr>\n";
  for (const auto& [claim, result] : page.claims) {
    const std::string link = link_of(page, claim.explanation);
    o << "<tr><td>" << escape(claim.claim) << "</td><td>" << escape(claim.where) << "</td><td>"
      << escape(result.measured) << "</td><td class=\"" << holds_class(result) << "\">" << holds_text(result)
      << "</td><td>" << (link.empty() ? "" : "<a href=\"" + escape(link) + "\">why</a>") << "</td></tr>\n";
  }
  o << "</table>\n";

  o << "<h2 id=\"figures\">Figures</h2>\n";
  for (const Figure& f : page.figures) {
    o << "<figure id=\"" << escape(f.spec.id) << "\">";
    if (!f.image.empty()) {
      o << "<img src=\"" << escape(f.image.string()) << "\" alt=\"" << escape(f.spec.caption) << "\">";
    } else {
      o << "<div class=\"notice\">not drawn</div>";
    }
    o << "<figcaption><b>" << escape(f.spec.paper.empty() ? f.spec.id : "Matches the paper's " + f.spec.paper) << ".</b> "
      << escape(f.spec.caption) << " <small>Runs: ";
    for (std::size_t i = 0; i < f.spec.runs.size(); ++i) o << (i ? ", " : "") << escape(f.spec.runs[i]);
    o << ". Data: <a href=\"data/" << escape(f.spec.id) << "/\">data/" << escape(f.spec.id) << "/</a>, script: <a href=\""
      << escape(f.spec.id) << ".gp\">" << escape(f.spec.id) << ".gp</a>.</small>";
    for (const std::string& note : f.notes) o << "<br><small>" << escape(note) << "</small>";
    o << "</figcaption></figure>\n";
  }

  o << "<h2 id=\"statistics\">Batch statistics</h2>\n<p>Mean &plusmn; standard deviation over seeds, with the 95 % "
       "confidence interval of the mean (Student t). A run without randomness runs once. All metrics of every run: "
       "<a href=\"../summary.csv\">summary.csv</a>, <a href=\"../runs.jsonl\">runs.jsonl</a>.</p>\n";
  if (page.aggregate) {
    std::vector<std::string> columns;
    if (!page.aggregate->rows.empty()) columns = key_metrics(page.aggregate->rows.front());
    o << "<div class=\"wide\"><table><tr><th>run</th><th>runs (failed)</th>";
    for (const std::string& c : columns) o << "<th>" << escape(c) << "</th>";
    o << "</tr>\n";
    for (const auto& row : page.aggregate->rows) {
      o << "<tr><td>" << escape(row.label) << "</td><td class=\"num\">" << row.runs << " (" << row.failed << ")</td>";
      for (const std::string& c : key_metrics(row)) {
        const study::Summary* s = page.aggregate->summary(row.label, c);
        o << "<td class=\"num\">" << (s ? summary_cell(*s) : "-") << "</td>";
      }
      o << "</tr>\n";
    }
    o << "</table></div>\n";

    o << "<h2 id=\"comparisons\">Paired comparisons</h2>\n<p>Over the seeds both runs have: the mean of b - a with its "
         "95 % interval, and the seeds each wins (lower is better).</p>\n<table><tr><th>a</th><th>b</th><th>metric</th>"
         "<th>seeds</th><th>b - a</th><th>95 % interval</th><th>a wins</th><th>b wins</th><th>a better</th></tr>\n";
    for (const auto& c : page.aggregate->comparisons) {
      o << "<tr><td>" << escape(c.spec.a) << "</td><td>" << escape(c.spec.b) << "</td><td>" << escape(c.spec.metric)
        << "</td><td class=\"num\">" << c.result.n << "</td><td class=\"num\">" << fixed(c.result.mean_difference)
        << "</td><td class=\"num\">[" << fixed(c.result.ci95_low) << ", " << fixed(c.result.ci95_high)
        << "]</td><td class=\"num\">" << c.result.wins_a << "</td><td class=\"num\">" << c.result.wins_b
        << "</td><td class=\"" << (c.result.a_better(c.lower_is_better) ? "yes\">yes" : "no\">no") << "</td></tr>\n";
    }
    o << "</table>\n";
  }

  o << "<h2 id=\"runs\">Each run</h2>\n";
  if (page.runs) {
    for (const RunData& run : *page.runs) {
      for (const std::string& note : run.notes) o << "<div class=\"notice\">" << escape(run.label) << ": " << escape(note) << "</div>\n";
    }
  }
  if (page.aggregate && page.records) {
    for (const auto& row : page.aggregate->rows) {
      const std::vector<std::string> columns = key_metrics(row);
      o << "<details><summary>" << escape(row.label) << " (" << row.runs << " runs";
      if (const study::RunSpec* spec = page.study ? page.study->find(row.label) : nullptr) {
        o << ", " << escape(spec->scenario.filename().string());
        for (const auto& [key, value] : spec->overrides) o << ", " << escape(key) << " = " << escape(value);
      }
      o << ")</summary><div class=\"wide\"><table><tr><th>seed</th><th>status</th>";
      for (const std::string& c : columns) o << "<th>" << escape(c) << "</th>";
      o << "<th>wall (s)</th></tr>\n";
      for (const study::RunRecord& r : *page.records) {
        if (r.label != row.label) continue;
        o << "<tr><td class=\"num\">" << r.seed << "</td><td>" << (r.ok ? "ok" : escape("failed: " + r.error)) << "</td>";
        for (const std::string& c : columns) {
          const double* v = r.metric(c);
          o << "<td class=\"num\">" << (v ? fixed(*v) : "-") << "</td>";
        }
        o << "<td class=\"num\">" << fixed(r.wall_seconds, 1) << "</td></tr>\n";
      }
      o << "</table></div></details>\n";
    }
  }
  o << "</body></html>\n";
  return o.str();
}

std::string results_markdown(const Page& page) {
  std::ostringstream o;
  o << "<!-- generated by tools/run_paper_study.sh (hov_report --update-doc); edit deploy/study/paper.yaml, "
       "not this table -->\n";
  o << page.markdown_source << "\n\n";
  if (page.aggregate) {
    o << "| run | runs | RMS pos after fault (m): mean +- sd [95 % CI] | min - max | RMS pos whole (m) | last window RMS (m) | "
         "max \\|T\\| (max over seeds) | commanded speed-limit violations (max) |\n|---|---|---|---|---|---|---|---|\n";
    for (const auto& row : page.aggregate->rows) {
      auto s = [&](const std::string& name) { return page.aggregate->summary(row.label, name); };
      std::string last_window;
      for (const auto& [named, summary] : row.metrics) {
        if (named.name.rfind("window_", 0) == 0 && named.name.find(".rms_position") != std::string::npos) last_window = named.name;
      }
      const study::Summary* after = s("after_fault.rms_position");
      const study::Summary* whole = s("whole.rms_position");
      const study::Summary* last = last_window.empty() ? nullptr : s(last_window);
      const study::Summary* thrust = s("max_thrust");
      const study::Summary* violations = s("commanded_speed_violations");
      o << "| " << row.label << " | " << row.runs << (row.failed ? " (" + std::to_string(row.failed) + " failed)" : "")
        << " | ";
      if (after && after->n > 0) {
        o << fixed(after->mean);
        if (after->interval_defined) o << " +- " << fixed(after->stddev) << " [" << fixed(after->ci95_low) << ", " << fixed(after->ci95_high) << "]";
        o << " | " << fixed(after->min) << " - " << fixed(after->max);
      } else {
        o << "- | -";
      }
      o << " | " << (whole && whole->n ? fixed(whole->mean) : "-") << " | " << (last && last->n ? fixed(last->mean) : "-")
        << " | " << (thrust && thrust->n ? fixed(thrust->max, 3) : "-") << " | "
        << (violations && violations->n ? fixed(violations->max, 0) : "-") << " |\n";
    }
    o << "\n| a | b | metric | seeds | b - a [95 % CI] | a wins / b wins | a better |\n|---|---|---|---|---|---|---|\n";
    for (const auto& c : page.aggregate->comparisons) {
      o << "| " << c.spec.a << " | " << c.spec.b << " | " << c.spec.metric << " | " << c.result.n << " | "
        << fixed(c.result.mean_difference) << " [" << fixed(c.result.ci95_low) << ", " << fixed(c.result.ci95_high)
        << "] | " << c.result.wins_a << " / " << c.result.wins_b << " | " << (c.result.a_better(c.lower_is_better) ? "yes" : "no")
        << " |\n";
    }
  }
  o << "\n| the paper's claim | where | measured | holds |\n|---|---|---|---|\n";
  for (const auto& [claim, result] : page.claims) {
    std::string measured = result.measured;
    std::string text = claim.claim;
    for (std::string* s : {&measured, &text}) {
      for (std::size_t i = 0; (i = s->find('|', i)) != std::string::npos; i += 2) s->replace(i, 1, "\\|");
    }
    o << "| " << text << " | " << claim.where << " | " << measured << " | " << holds_text(result) << " |\n";
  }
  return o.str();
}

void update_document(const fs::path& doc, const std::string& markdown) {
  std::ifstream in(doc, std::ios::binary);
  if (!in) throw std::runtime_error(doc.string() + ": cannot open");
  std::ostringstream text;
  text << in.rdbuf();
  std::string all = text.str();
  const std::string begin = "<!-- study:begin -->", end = "<!-- study:end -->";
  const auto b = all.find(begin), e = all.find(end);
  if (b == std::string::npos || e == std::string::npos || e < b) {
    throw std::runtime_error(doc.string() + ": no '" + begin + "' ... '" + end + "' block to replace");
  }
  all.replace(b + begin.size(), e - b - begin.size(), "\n" + markdown);
  std::ofstream out(doc, std::ios::binary | std::ios::trunc);
  out << all;
  if (!out) throw std::runtime_error(doc.string() + ": write failed");
}

}  // namespace hov::report
