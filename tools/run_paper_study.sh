#!/usr/bin/env bash
# The paper study in one command: installs what is missing and builds (tools/build.sh), runs every
# scenario of the paper's sections 4.1-4.4 over 30 seeds where randomness enters
# (deploy/study/paper.yaml; hov_batch, in parallel on all cores, with a progress bar), draws the
# paper's figures and writes the report page (hov_report), and prints where it is.
# Idempotent and resumable: run it again after an interruption and only the missing runs are run.
#
#   bash tools/run_paper_study.sh                 # the study in build/paper_study/
#   bash tools/run_paper_study.sh --update-docs   # ... and the generated tables of docs/RESULTS.md
#   HOV_STUDY_DIR=/tmp/study bash tools/run_paper_study.sh
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
update_docs=0
for arg in "$@"; do
  case "$arg" in
    --update-docs) update_docs=1 ;;
    -h|--help) sed -n '2,11p' "$0"; exit 0 ;;
    *) echo "run_paper_study.sh: unknown argument '$arg' (see --help)" >&2; exit 1 ;;
  esac
done
bash "$root/tools/build.sh"
build_dir="${HOV_BUILD_DIR:-$root/build}"
out="${HOV_STUDY_DIR:-$build_dir/paper_study}"
cd "$root"  # the generated tables name the study and the batch relative to the repository
start=$(date +%s)
status=0
"$build_dir/bin/hov_batch" "$root/deploy/study/paper.yaml" --out "$out" --progress || status=$?
if [ $status -ne 0 ] && [ $status -ne 2 ]; then exit $status; fi  # 2: a run failed; the report says which
report_args=("$out")
if [ $update_docs -eq 1 ]; then report_args+=(--update-doc "$root/docs/RESULTS.md"); fi
"$build_dir/bin/hov_report" "${report_args[@]}" || status=$?
echo "paper study: $(($(date +%s) - start)) s; open $out/report/index.html"
exit $status
