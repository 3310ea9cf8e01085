#!/usr/bin/env bash
# tools/check_tracked_files.sh: refuses a repository that tracks a core dump, a recording or a file
# over 1 MB outside tests/data/, accepts the same files untracked or as test data, and passes on
# this checkout (skipped, exit 77, when the source is not a git checkout).
set -uo pipefail
source_dir="$1"
check="$source_dir/tools/check_tracked_files.sh"
failures=0
fail() { echo "FAIL: $*" >&2; failures=$((failures + 1)); }
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT

repo="$work/repo"
git init -q "$repo"
git -C "$repo" config user.email test@example.invalid
git -C "$repo" config user.name test
mkdir -p "$repo/tests/data" "$repo/sub"
head -c 2000000 /dev/zero > "$repo/sub/big.bin"
head -c 2000000 /dev/zero > "$repo/tests/data/big_fixture.bin"
head -c 1048576 /dev/zero > "$repo/exactly_1MiB.bin"
echo x > "$repo/core"
echo x > "$repo/sub/core.1234"
echo x > "$repo/run.mcap"
echo x > "$repo/score"          # ends in "core" but is no core dump
echo x > "$repo/core.yaml"      # neither
# A .gitignore whose core-dump rule also ignores new sources of a tracked directory lib/core/.
printf 'core\n' > "$repo/.gitignore"
mkdir -p "$repo/lib/core" "$repo/lib/other"
echo x > "$repo/lib/core/a.cpp"
echo x > "$repo/lib/other/b.cpp"
git -C "$repo" add -f . > /dev/null
git -C "$repo" commit -qm fixture

out=$(bash "$check" "$repo" 2>&1); rc=$?
[ "$rc" = 1 ] || fail "expected exit 1 on the fixture, got $rc: $out"
for expected in "tracked file over 1 MB: sub/big.bin (2000000 bytes" "tracked core dump: core" \
                "tracked core dump: sub/core.1234" "tracked recording: run.mcap" \
                'ignored source directory: new source files in lib/core/ would not be committed (rule .gitignore:1 "core")'; do
  grep -qF "$expected" <<< "$out" || fail "missing '$expected' in: $out"
done
for unexpected in big_fixture exactly_1MiB score core.yaml lib/other; do
  grep -qF "$unexpected" <<< "$out" && fail "'$unexpected' reported: $out"
done

git -C "$repo" rm -q --cached core sub/core.1234 run.mcap sub/big.bin
printf 'core\n!lib/core/\n' > "$repo/.gitignore"
git -C "$repo" add .gitignore
git -C "$repo" commit -qm clean
out=$(bash "$check" "$repo" 2>&1); rc=$?
[ "$rc" = 0 ] || fail "expected exit 0 once untracked (the files still on disk), got $rc: $out"

out=$(bash "$check" "$work" 2>&1); rc=$?
[ "$rc" = 77 ] || fail "expected 77 outside a git checkout, got $rc: $out"

if git -C "$source_dir" rev-parse --is-inside-work-tree > /dev/null 2>&1; then
  out=$(bash "$check" "$source_dir" 2>&1) || fail "this checkout: $out"
  echo "$out"
fi
[ "$failures" = 0 ] && echo "tracked_files: all checks passed"
exit $((failures > 0))
