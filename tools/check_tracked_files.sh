#!/usr/bin/env bash
# Fails (exit 1) when the repository tracks what must not be committed: a file over 1 MB that is
# not test data (tests/data/), a core dump (core, core.N, vgcore.N) or a recording (*.mcap); or
# when its .gitignore would keep a new source file (.cpp, .hpp, .h, .sh, .idl) out of a directory
# that holds tracked files (as a rule "core" for core dumps once ignored all of common/core/).
# Usage: tools/check_tracked_files.sh [REPOSITORY]   (default: this checkout; exit 77 if not a git checkout)
set -euo pipefail
if [ "${1:-}" = "--help" ] || [ "${1:-}" = "-h" ]; then
  sed -n '2,4p' "$0" | sed 's/^# \{0,1\}//'
  exit 0
fi
repo="${1:-$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)}"
limit_bytes=$((1024 * 1024))
if ! git -C "$repo" rev-parse --is-inside-work-tree > /dev/null 2>&1; then
  echo "$repo is not a git checkout: nothing to check" >&2
  exit 77
fi
status=0
while IFS= read -r -d '' path; do
  base="${path##*/}"
  case "$base" in
    core | core.[0-9]* | vgcore.[0-9]*)
      echo "tracked core dump: $path" >&2
      status=1
      continue
      ;;
    *.mcap)
      echo "tracked recording: $path" >&2
      status=1
      continue
      ;;
  esac
  [ -f "$repo/$path" ] || continue  # deleted in the work tree, not yet committed
  size=$(stat -c %s "$repo/$path")
  if [ "$size" -gt "$limit_bytes" ] && [[ "$path" != tests/data/* ]]; then
    echo "tracked file over 1 MB: $path ($size bytes; test data belongs in tests/data/)" >&2
    status=1
  fi
done < <(git -C "$repo" ls-files -z)
# A new source file in every directory of tracked files, asked of the ignore rules (nothing is
# written): one line per directory, with the rule that ignores it.
while IFS=$'\t' read -r rule dir; do
  echo "ignored source directory: new source files in $dir/ would not be committed (rule $rule)" >&2
  status=1
done < <(git -C "$repo" ls-files -z | xargs -0 -r -n1 dirname | sort -u |
           while IFS= read -r dir; do
             for ext in cpp hpp h sh idl; do printf '%s/new_source_file.%s\n' "$dir" "$ext"; done
           done | sed 's|^\./||' | git -C "$repo" check-ignore --no-index -v --stdin 2>/dev/null |
           awk -F'\t' '{ split($1, r, ":"); d = $2; sub(/\/[^\/]*$/, "", d); print r[1] ":" r[2] " \"" r[3] "\"\t" d }' | sort -u)
if [ "$status" = 0 ]; then echo "tracked files: no core dump, recording or file over 1 MB outside tests/data/; no source directory ignored"; fi
exit $status
