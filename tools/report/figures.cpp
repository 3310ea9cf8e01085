// The report's figures: for each FigureSpec the columns it draws are written to data files, and a
// gnuplot script that reads them makes one SVG (gnuplot's svg terminal: no fonts or cairo needed,
// the browser scales it).
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>

#include "report.hpp"
#include "sim/csv_writer.hpp"

namespace hov::report {

namespace fs = std::filesystem;

std::string RunData::legend() const {
  const std::string name = scenario ? scenario->file.stem().string() : std::string("recording");
  std::string text = label + ": " + name;
  if (series && series->source.extension() == ".mcap") text += " (recording)";
  return text;
}

bool RunData::cut_short() const {
  return series && (series->truncated || (scenario && static_cast<int>(series->size()) < scenario->total_steps()));
}

namespace {

/// A string for a gnuplot single-quoted literal.
std::string quoted(const std::string& text) {
  std::string out = "'";
  for (char c : text) {
    out += c;
    if (c == '\'') out += '\'';
  }
  return out + "'";
}

/// A string for a POSIX shell single-quoted word.
std::string shell_quoted(const std::string& text) {
  std::string out = "'";
  for (char c : text) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}

/// Writes the named columns of a series; returns false (and a note) if one is missing.
bool write_columns(const study::Series& series, const std::vector<std::string>& names, const fs::path& file,
                   std::vector<std::string>& notes) {
  std::vector<const std::vector<double>*> columns;
  for (const std::string& name : names) {
    const std::vector<double>* column = series.column(name);
    if (!column) {
      notes.push_back(series.label + ": no column " + name + " in " + series.source.string());
      return false;
    }
    columns.push_back(column);
  }
  std::ofstream out(file);
  out << "#";
  for (const std::string& name : names) out << ' ' << name;
  out << "\n# from " << series.source.string() << (series.truncated ? " (cut short)" : "") << "\n";
  char number[32];
  for (std::size_t row = 0; row < series.size(); ++row) {
    for (std::size_t c = 0; c < columns.size(); ++c) {
      const double v = (*columns[c])[row];
      if (std::isfinite(v)) {
        std::snprintf(number, sizeof number, "%.17g", v);
      } else {
        std::snprintf(number, sizeof number, "NaN");
      }
      out << (c == 0 ? "" : " ") << number;
    }
    out << '\n';
  }
  if (!out) {
    notes.push_back(file.string() + ": write failed");
    return false;
  }
  return true;
}

int thrusters_of(const study::Series& series) {
  int n = 0;
  while (series.column(sim::thrust_column(n))) ++n;
  return n;
}

struct Script {
  std::ostringstream text;
  void head(const std::string& id, int width, int height) {
    text << "set terminal svg size " << width << "," << height
         << " dynamic noenhanced font 'Sans,11' background rgb 'white'\n"
         << "set output " << quoted(id + ".svg") << "\n"
         << "set datafile missing 'NaN'\nset grid\nset key below\n";
  }
  void fault_mark(const RunData& first) {
    if (!first.scenario || first.scenario->first_fault_time() < 0) return;
    const double t = first.scenario->first_fault_time();
    text << "set arrow from " << t << ", graph 0 to " << t << ", graph 1 nohead dt 3 lw 1.5 lc rgb '#c00000'\n"
         << "set label 'fault' at " << t << ", graph 0.94 offset 0.5,0 tc rgb '#c00000'\n";
  }
};

}  // namespace

Figure draw(const study::FigureSpec& spec, const std::vector<const RunData*>& all_runs,
            const std::vector<study::RunRecord>& records, const fs::path& out) {
  Figure figure;
  figure.spec = spec;
  const fs::path data_dir = out / "data" / spec.id;
  std::error_code ec;
  fs::create_directories(data_dir, ec);
  const std::string data = "data/" + spec.id + "/";
  Script script;
  std::vector<const RunData*> runs;  // those with what the figure needs

  if (spec.kind == "distribution") {
    script.head(spec.id, 960, 540);
    std::ostringstream xtics, plots;
    int index = 0;
    for (const RunData* run : all_runs) {
      const auto values = study::values_by_seed(records, run->label, spec.metric);
      if (values.empty()) {
        figure.notes.push_back(run->label + ": no finished run with " + spec.metric);
        continue;
      }
      ++index;
      std::ofstream file(data_dir / (run->label + ".dat"));
      file << "# seed " << spec.metric << "\n";
      char number[32];
      for (const auto& [seed, value] : values) {
        std::snprintf(number, sizeof number, "%.17g", value);
        file << seed << ' ' << number << '\n';
      }
      xtics << (index > 1 ? ", " : "") << quoted(run->label) << " " << index;
      plots << (index > 1 ? ", \\\n     " : "") << quoted(data + run->label + ".dat") << " using (" << index
            << "):2 with boxplot lc rgb '#4060a0' notitle, " << quoted(data + run->label + ".dat") << " using ("
            << index << "):2 with points pt 7 ps 0.35 lc rgb 'black' notitle";
    }
    if (index == 0) return figure;
    script.text << "set style fill solid 0.25 border -1\nset style boxplot nooutliers\nset xtics (" << xtics.str()
                << ") rotate by -30\nset xrange [0.4:" << index + 0.6 << "]\nset ylabel " << quoted(spec.metric)
                << "\nset title " << quoted(spec.metric + " over seeds (each point a seed)") << "\nplot " << plots.str()
                << "\n";
  } else {
    for (const RunData* run : all_runs) {
      if (!run->series || run->series->size() == 0) {
        figure.notes.push_back(run->label + ": no time series");
        continue;
      }
      runs.push_back(run);
    }
    if (runs.empty()) return figure;
    const RunData& first = *runs.front();
    const double duration = first.scenario ? first.scenario->duration : first.series->column("t")->back();
    auto legend = [](const RunData* run) { return quoted(run->legend() + (run->cut_short() ? " (cut short)" : "")); };
    // One panel per entry of `panels`: a column per run (and an optional truth/limit overlay).
    struct Panel {
      std::string column, ylabel;
      std::string overlay;  // gnuplot plot elements appended to the panel
    };
    std::vector<Panel> panels;
    std::vector<std::string> columns{"t"};
    int layout_rows = 1, layout_cols = 1;
    if (spec.kind == "track3d") {
      script.head(spec.id, 960, 720);
      std::vector<std::string> reference{"x_d", "y_d", "z_d"};
      if (!write_columns(*first.series, reference, data_dir / "reference.dat", figure.notes)) return figure;
      std::ostringstream plots;
      plots << quoted(data + "reference.dat") << " using 1:2:3 with lines dt 2 lw 2 lc rgb 'black' title 'reference'";
      for (const RunData* run : runs) {
        if (!write_columns(*run->series, {"t", "x", "y", "z"}, data_dir / (run->label + ".dat"), figure.notes)) continue;
        plots << ", \\\n      " << quoted(data + run->label + ".dat") << " using 2:3:4 with lines lw 1.5 title "
              << legend(run);
      }
      script.text << "set xlabel 'x north (m)'\nset ylabel 'y east (m)'\nset zlabel 'z down (m)' rotate parallel\n"
                  << "set key top center horizontal\nset view 60, 30, 1.1, 1.15\nset zrange [*:*] reverse\nset ticslevel 0\nsplot " << plots.str() << "\n";
    } else {
      if (spec.kind == "speeds") {
        const char* names[4] = {"u_r", "v_r", "w_r", "r_r"};
        const char* labels[4] = {"u (m/s)", "v (m/s)", "w (m/s)", "r (rad/s)"};
        for (int d = 0; d < 4; ++d) {
          Panel p{names[d], labels[d], ""};
          if (first.scenario && first.scenario->controller == sim::ControllerType::kCascade) {
            std::ostringstream o;
            o << ", " << first.scenario->kinematics.speed_max(d) << " with lines dt 2 lc rgb 'black' title 'MPC limits', "
              << first.scenario->kinematics.speed_min(d) << " with lines dt 2 lc rgb 'black' notitle";
            p.overlay = o.str();
          }
          panels.push_back(p);
        }
        layout_rows = 2;
        layout_cols = 2;
      } else if (spec.kind == "thrusts") {
        const int n = thrusters_of(*first.series);
        for (int i = 0; i < n; ++i) {
          const std::string column = sim::thrust_column(i);
          panels.push_back({column, column + " (normalised)",
                            ", 1 with lines dt 2 lc rgb 'black' title '|T| = 1', -1 with lines dt 2 lc rgb 'black' notitle"});
        }
        layout_cols = 2;
        layout_rows = (n + 1) / 2;
      } else if (spec.kind == "errors") {
        panels.push_back({"position_error", "position error |p - p_d| (m)", ""});
        panels.push_back({"heading_error", "heading error (rad)", ""});
        layout_rows = 2;
      } else if (spec.kind == "current_estimate") {
        const char* axes[3] = {"x", "y", "z"};
        if (!write_columns(*first.series, {"t", "current_x", "current_y", "current_z"}, data_dir / "truth.dat",
                           figure.notes)) {
          return figure;
        }
        for (int a = 0; a < 3; ++a) {
          panels.push_back({std::string("estimate_") + axes[a], std::string("current ") + axes[a] + " (m/s)",
                            ", " + quoted(data + "truth.dat") + " using 1:" + std::to_string(a + 2) +
                                " with lines dt 2 lw 2 lc rgb 'black' title 'true current'"});
        }
        layout_rows = 3;
      }
      for (const Panel& p : panels) columns.push_back(p.column);
      std::vector<const RunData*> written;
      for (const RunData* run : runs) {
        if (write_columns(*run->series, columns, data_dir / (run->label + ".dat"), figure.notes)) written.push_back(run);
      }
      if (written.empty()) return figure;
      script.head(spec.id, 960, 300 * layout_rows + 80);
      script.fault_mark(first);
      if (spec.time_to > spec.time_from) {
        script.text << "set xrange [" << spec.time_from << ":" << spec.time_to << "]\n";
      } else {
        script.text << "set xrange [0:" << duration << "]\n";
      }
      script.text << "set xlabel 't (s)'\n";
      script.text << "set multiplot layout " << layout_rows << "," << layout_cols << "\n";
      for (std::size_t p = 0; p < panels.size(); ++p) {
        // The legend once, inside the first panel (below it, it would shrink that panel alone).
        if (p == 0 && panels.size() > 1) script.text << "set key inside top right opaque box\n";
        if (p == 1) script.text << "unset key\n";
        script.text << "set ylabel " << quoted(panels[p].ylabel) << "\nplot ";
        for (std::size_t r = 0; r < written.size(); ++r) {
          script.text << (r ? ", " : "") << quoted(data + written[r]->label + ".dat") << " using 1:" << p + 2
                      << " with lines lw 1.2 title " << legend(written[r]);
        }
        script.text << panels[p].overlay << "\n";
      }
      script.text << "unset multiplot\n";
    }
  }
  const fs::path script_file = out / (spec.id + ".gp");
  {
    std::ofstream file(script_file);
    file << "# " << (spec.paper.empty() ? spec.id : spec.paper) << ": " << spec.caption << "\n" << script.text.str();
  }
  const fs::path image = out / (spec.id + ".svg");
  fs::remove(image, ec);
  const std::string command = "cd " + shell_quoted(out.string()) + " && gnuplot " + shell_quoted(spec.id + ".gp") +
                              " 2> " + shell_quoted(spec.id + ".gnuplot.log");
  const int status = std::system(command.c_str());
  if (status != 0 || !fs::exists(image) || fs::file_size(image, ec) == 0) {
    figure.notes.push_back("gnuplot failed (status " + std::to_string(status) + "): see " + spec.id + ".gnuplot.log");
    return figure;
  }
  figure.image = spec.id + ".svg";
  return figure;
}

}  // namespace hov::report
