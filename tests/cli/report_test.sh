#!/usr/bin/env bash
# hov_batch + hov_report end to end, on a small study (scenario (a) and the NMPC shortened to 12 s,
# a fault at 4 s, 3 seeds):
#  - every figure's data file has the run's number of steps and the run's values (the series CSV,
#    and a recording of the same run written by hov_scenario --mcap);
#  - a series or a recording cut short gives a report that says so (exit 2), not a crash;
#  - headless Chromium opens index.html from the file system: every figure loads (no broken image)
#    and the claims table is there; a screenshot goes to $HOV_REPORT_SCREENSHOT when set.
# Usage: report_test.sh BIN_DIR REPO_ROOT
set -u
bin="$1"
root="$2"
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT
failures=0
fail() { echo "FAIL $*"; failures=$((failures + 1)); }
ok() { echo "ok   $*"; }

scenarios="$root/deploy/scenarios"
short='duration: 12, faults: [{time: 4, efficiency: [0.6, 0.6, 1, 1, 1, 1]}], metrics.settle_windows: [[8, 12]]'
cat > "$tmp/study.yaml" <<EOF
name: small
seeds: 3
runs:
  - label: a
    scenario: $scenarios/a_qpso_mpc_hybrid.yaml
    set: {$short, kinematics.qpso: {population: 10, iterations: 8}}
  - label: a_pi
    scenario: $scenarios/a_qpso_mpc_hybrid.yaml
    set: {$short, kinematics.qpso: {population: 10, iterations: 8}, observer.type: pi}
    seeds: 1
  - label: i
    scenario: $scenarios/i_nmpc.yaml
    set: {$short, dynamics.model_error: exact}
figures:
  - {id: tracks, paper: Fig. 8, kind: track3d, runs: [a, i], caption: "tracks"}
  - {id: speeds, paper: Fig. 9, kind: speeds, runs: [a, i], caption: "speeds"}
  - {id: thrusts, paper: Fig. 10, kind: thrusts, runs: [a, i], caption: "thrusts"}
  - {id: errors, paper: Fig. 12, kind: errors, runs: [a, i], caption: "errors"}
  - {id: current, paper: Fig. 7, kind: current_estimate, runs: [a, a_pi], caption: "current"}
  - {id: spread, kind: distribution, metric: after_fault.rms_position, runs: [a, i], caption: "spread"}
claims:
  - {claim: "thrust within 1", test: at_most, runs: [a], metric: max_thrust, value: 1.0, over: max}
  - {claim: "NMPC better before the fault", test: better, runs: [i, a], metric: before_fault.rms_position}
EOF

out="$(cd "$tmp" && "$bin/hov_batch" study.yaml --out batch -j 2 --no-progress 2>&1)"
status=$?
if [ $status -ne 0 ]; then fail "hov_batch exit $status"; echo "$out"; else ok "hov_batch: $(head -1 <<<"$out")"; fi
lines=$(wc -l < "$tmp/batch/runs.jsonl")
[ "$lines" -eq 5 ] && ok "5 records (a x 3 seeds, a_pi x 1, i x 1: no randomness with the exact model)" || fail "runs.jsonl has $lines records, expected 5"

out="$("$bin/hov_report" "$tmp/batch" 2>&1)"
status=$?
if [ $status -ne 0 ]; then fail "hov_report exit $status"; echo "$out"; else ok "hov_report: $(tail -1 <<<"$out")"; fi
report="$tmp/batch/report"
for id in tracks speeds thrusts errors current spread; do
  [ -s "$report/$id.svg" ] && ok "figure $id drawn" || { fail "figure $id missing"; cat "$report/$id.gnuplot.log" 2>/dev/null; }
done

# compare_columns DAT CSV NAME... : the data file's columns equal the CSV's named columns, row by row.
# tol: relative tolerance (0: bit-equal doubles).
compare_columns() {
  local dat="$1" csv="$2"
  shift 2
  awk -v names="$*" -v tol="${tol:-0}" '
    function near(x, y,   d, m) { d = x - y; if (d < 0) d = -d; m = y < 0 ? -y : y; return d <= tol * (m > 1 ? m : 1) }
    BEGIN { n = split(names, want, " ") }
    FNR == NR { if (FNR == 1) { for (i = 1; i <= NF; i++) col[$i] = i; next }
                rows++; for (k = 1; k <= n; k++) v[rows, k] = $(col[want[k]]) + 0; next }
    /^#/ { next }
    { dat++; split($0, f, " "); for (k = 1; k <= n; k++) if (!near(f[k] + 0, v[dat, k])) { bad++; if (bad < 4) print "row " dat " " want[k] ": " f[k] " != " v[dat, k] } }
    END { if (dat != rows) print "rows: " dat " in the data file, " rows " in the series"; exit (bad > 0 || dat != rows) }
  ' FS="," "$csv" FS=" " "$dat"
}
series="$tmp/batch/series/a/seed_1.csv"
steps=$(($(wc -l < "$series") - 1))
[ "$steps" -eq 120 ] && ok "series of a has 120 steps" || fail "series of a has $steps steps, expected 120"
if compare_columns "$report/data/errors/a.dat" "$series" t position_error heading_error; then ok "errors/a.dat = the series' t, position_error, heading_error"; else fail "errors/a.dat differs from the series"; fi
if compare_columns "$report/data/thrusts/a.dat" "$series" t T1 T2 T3 T4 T5 T6; then ok "thrusts/a.dat = the series' thrusts"; else fail "thrusts/a.dat differs"; fi
if compare_columns "$report/data/tracks/a.dat" "$series" t x y z; then ok "tracks/a.dat = the series' positions"; else fail "tracks/a.dat differs"; fi
if compare_columns "$report/data/speeds/i.dat" "$tmp/batch/series/i/seed_1.csv" t u_r v_r w_r r_r; then ok "speeds/i.dat = the NMPC series' speeds"; else fail "speeds/i.dat differs"; fi
if compare_columns "$report/data/current/a_pi.dat" "$tmp/batch/series/a_pi/seed_1.csv" t estimate_x estimate_y estimate_z; then ok "current/a_pi.dat = the PI observer's estimates"; else fail "current/a_pi.dat differs"; fi
spread=$(grep -vc '^#' "$report/data/spread/a.dat")
[ "$spread" -eq 3 ] && ok "the distribution of a has its 3 seeds" || fail "distribution of a has $spread values"
grep -q 'thrust within 1' "$report/index.html" && grep -q 'class="claims"' "$report/index.html" && ok "claims table in index.html" || fail "no claims table"

# A recording of the same run (seed 1 of a) drawn instead of the in-process series: the same values.
sed -e 's/^duration: 200.0/duration: 12.0/' -e 's/{time: 50.0,/{time: 4.0,/' \
    -e 's/^  qpso: {population: 50, iterations: 50}.*/  qpso: {population: 10, iterations: 8}/' \
    -e 's/^  settle_windows: .*/  settle_windows: [[8, 12]]/' "$scenarios/a_qpso_mpc_hybrid.yaml" > "$scenarios/.report_test_$$.yaml"
"$bin/hov_scenario" "$scenarios/.report_test_$$.yaml" --no-progress --csv "$tmp/a.csv" --mcap "$tmp/a.mcap" > /dev/null 2>&1
rm -f "$scenarios/.report_test_$$.yaml"
if cmp -s <(cut -d, -f2-5 "$tmp/a.csv") <(cut -d, -f2-5 "$series"); then ok "hov_scenario's run equals the batch's seed 1"; else fail "hov_scenario's run differs from the batch's seed 1"; fi
out="$("$bin/hov_report" "$tmp/batch" --run a="$tmp/a.mcap" --out "$tmp/from_mcap" 2>&1)"
status=$?
[ $status -eq 0 ] && ok "report from a recording" || { fail "report from a recording: exit $status"; echo "$out"; }
# (t: the recording has the source time k T, the CSV prints it to the millisecond)
if tol=1e-12 compare_columns "$tmp/from_mcap/data/errors/a.dat" "$tmp/a.csv" t position_error heading_error; then ok "errors from the recording = the CSV's (1e-12)"; else fail "errors from the recording differ from the CSV"; fi
if tol=1e-12 compare_columns "$tmp/from_mcap/data/thrusts/a.dat" "$tmp/a.csv" t T1 T2 T3 T4 T5 T6; then ok "thrusts from the recording = the CSV's (1e-12)"; else fail "thrusts from the recording differ"; fi

# Cut short: a CSV cut in the middle of a line, a recording cut in the middle of a chunk.
head -c $(($(stat -c %s "$series") * 2 / 3)) "$series" > "$tmp/cut.csv"
complete=$(($(wc -l < "$tmp/cut.csv") - 1))
out="$("$bin/hov_report" "$tmp/batch" --run a="$tmp/cut.csv" --out "$tmp/cut_csv" 2>&1)"
status=$?
[ $status -eq 2 ] && ok "a cut CSV: exit 2" || { fail "a cut CSV: exit $status, expected 2"; echo "$out"; }
grep -q "cut short: $complete of 120 steps" "$tmp/cut_csv/index.html" && ok "the page says: cut short, $complete of 120 steps" || fail "the page does not say the CSV is cut short"
[ "$(grep -vc '^#' "$tmp/cut_csv/data/errors/a.dat")" -eq "$complete" ] && ok "the figure holds the $complete complete steps" || fail "errors/a.dat of the cut CSV"
head -c $(($(stat -c %s "$tmp/a.mcap") / 2)) "$tmp/a.mcap" > "$tmp/cut.mcap"
out="$("$bin/hov_report" "$tmp/batch" --run a="$tmp/cut.mcap" --out "$tmp/cut_mcap" 2>&1)"
status=$?
[ $status -eq 2 ] && ok "a cut recording: exit 2" || { fail "a cut recording: exit $status, expected 2"; echo "$out"; }
grep -q "cut short: [0-9]* of 120 steps (the file ends inside a record)" "$tmp/cut_mcap/index.html" && ok "the page says the recording is cut short" || fail "the page does not say the recording is cut short"
[ -s "$tmp/cut_mcap/errors.svg" ] && ok "figures drawn from what the cut recording holds" || fail "no figure from the cut recording"

# Bad input: errors that name what is wrong.
out="$("$bin/hov_report" "$tmp/batch" --run z="$tmp/a.csv" 2>&1)"
[ $? -eq 1 ] && grep -q "no run labelled z" <<<"$out" && ok "unknown --run label: $out" || fail "unknown --run label: $out"
out="$("$bin/hov_report" "$tmp/nothing" 2>&1)"
[ $? -eq 1 ] && grep -q "nothing: not a folder" <<<"$out" && ok "missing batch: $out" || fail "missing batch: $out"

# A real browser: every image loads, the claims table is there.
chrome="$(command -v chromium || command -v chromium-browser || true)"
if [ -z "$chrome" ]; then
  fail "chromium not found (tools/setup.sh installs it)"
else
  sed 's|</body>|<script>window.addEventListener("load",()=>{const i=[...document.images];const good=i.filter(x=>x.complete\&\&x.naturalWidth>0).length;document.body.insertAdjacentHTML("beforeend","<p id=check>IMAGES "+good+" OF "+i.length+" CLAIMS "+document.querySelectorAll("table.claims tr").length+"</p>")});</script></body>|' \
    "$report/index.html" > "$report/check.html"
  dom="$(timeout 120 "$chrome" --headless --no-sandbox --disable-gpu --disable-dev-shm-usage --user-data-dir="$tmp/chrome" \
           --virtual-time-budget=10000 --dump-dom "file://$report/check.html" 2>/dev/null)"
  check="$(grep -o 'IMAGES [0-9]* OF [0-9]* CLAIMS [0-9]*' <<<"$dom")"
  if [ "$check" = "IMAGES 6 OF 6 CLAIMS 3" ]; then ok "Chromium: $check (header + 2 claims)"; else fail "Chromium: '$check', expected 'IMAGES 6 OF 6 CLAIMS 3'"; fi
  if [ -n "${HOV_REPORT_SCREENSHOT:-}" ]; then
    timeout 120 "$chrome" --headless --no-sandbox --disable-gpu --disable-dev-shm-usage --user-data-dir="$tmp/chrome" \
      --window-size=1200,4000 --screenshot="$HOV_REPORT_SCREENSHOT" "file://$report/index.html" > /dev/null 2>&1
    echo "screenshot: $HOV_REPORT_SCREENSHOT"
  fi
fi

echo "$failures failure(s)"
[ $failures -eq 0 ]
