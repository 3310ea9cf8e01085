#!/usr/bin/env bash
# The Debian package (README.md "Install on the vehicle's computers"), built and used as a vehicle's
# computer would: nothing from the source or build tree.
#
#   package_test.sh BUILD_DIR SOURCE_DIR DOMAIN build      cpack -G DEB into BUILD_DIR/package/; its
#       metadata (dpkg-deb --info: name, version of the project, Depends from dpkg-shlibdeps with
#       Fast DDS, no maintainer scripts) and contents (every program, the deployable files equal to
#       deploy/, no private key, no path into the source or build tree in any file)
#   package_test.sh BUILD_DIR SOURCE_DIR DOMAIN extracted  dpkg-deb -x into an empty directory; the
#       lockstep paper stack run by the extracted hov_launch from the extracted files, with an empty
#       environment and (as root) the source and build trees hidden under empty tmpfs mounts, equals
#       the extracted in-process runner step by step; systemd-analyze verify on the units the
#       extracted launcher emits (local, netns, ssh and realtime components)
#   package_test.sh BUILD_DIR SOURCE_DIR DOMAIN installed  (root) apt-get install of the package
#       into a throw-away root (overlays on /usr and /var in a private mount namespace): the
#       lockstep paper stack on three test hosts (network namespaces, two discovery servers) from
#       installed files only, equal to the in-process run, its units verified; dpkg -r leaves
#       nothing. Without root: skipped (exit 77) with the reason.
#
# The cases after build need the package it made (ctest: fixture hov_package).
set -uo pipefail
build="$(cd "$1" && pwd -P)"; source_dir="$(cd "$2" && pwd -P)"; domain="$3"; case_name="$4"
pkg_dir="$build/package"
failures=0
fail() { echo "FAIL: $*"; failures=$((failures + 1)); }
ok() { echo "ok   $*"; }
finish() {
  if [ "$failures" -gt 0 ]; then echo "$failures check(s) failed"; exit 1; fi
  echo "all checks passed"
  exit 0
}
# Outside both trees, so that hiding them hides none of the test's own files.
tmp="$(mktemp -d /tmp/hov_package_test.XXXXXX)"
cleanups=()
cleanup() {
  local c
  for c in "${cleanups[@]}"; do eval "$c" >/dev/null 2>&1; done
  rm -rf "$tmp"
}
trap cleanup EXIT

deb_file() {
  local debs=("$pkg_dir"/hov-ftc_*.deb)
  [ -f "${debs[0]}" ] || { echo "FAIL: no package in $pkg_dir (run the build case first: ctest -R package_build)"; exit 1; }
  printf '%s' "${debs[0]}"
}

# The programs the package must hold: every components/NAME and tools/NAME with a main.cpp, and hov_pki.
expected_programs() {
  local d
  for d in "$source_dir"/components/*/main.cpp "$source_dir"/tools/*/main.cpp; do
    printf 'hov_%s\n' "$(basename "$(dirname "$d")")"
  done
  printf 'hov_pki\n'
}

# A CSV without the two solve-time columns (wall-clock figures, not part of the trajectory).
trajectory() {
  awk -F, 'NR == 1 { for (i = 1; i <= NF; i++) if ($i == "kinematics_us" || $i == "allocation_us") skip[i] = 1 }
           { line = ""; for (i = 1; i <= NF; i++) if (!skip[i]) line = line (line == "" ? "" : ",") $i; print line }' "$1"
}

# The metrics table (up to the solve times, which are wall clock) of a runner's or monitor's output.
metrics_table() { grep -vE '^[a-z0-9_]+ *\| ' "$1" | sed -n '/^solve time/q;p' | grep -v '^$'; }

# Runs "$@" with an empty environment (PATH for the system's programs only, so the launcher finds
# the components next to itself or nowhere) and, as root, the source and build trees hidden.
can_hide=0
if [ "$(id -u)" = 0 ] && unshare --mount -- mount -t tmpfs -o size=1m probe /mnt >/dev/null 2>&1; then can_hide=1; fi
hide_trees_and_run() {
  if [ "$can_hide" = 1 ]; then
    unshare --mount -- bash -c '
      for d in "$HIDE_BUILD" "$HIDE_SOURCE"; do [ -d "$d" ] && mount -t tmpfs -o size=1m hidden "$d"; done
      [ -z "$(ls -A "$HIDE_SOURCE")" ] || { echo "FAIL: the source tree is still visible"; exit 99; }
      exec env -i PATH=/usr/sbin:/usr/bin:/sbin:/bin HOME="$HOME_DIR" "$@"' _ "$@"
  else
    env -i PATH=/usr/sbin:/usr/bin:/sbin:/bin HOME="$HOME_DIR" "$@"
  fi
}
export HIDE_BUILD="$build" HIDE_SOURCE="$source_dir" HOME_DIR="$tmp/home"
mkdir -p "$tmp/home"

# The lockstep paper stack of PREFIX (an extracted or installed /usr) against the in-process run.
# $1: the prefix ("" when installed), $2: the stack file, $3: the run's name; extra launcher args.
compare_stack_with_in_process() {
  local prefix="$1" stack="$2" name="$3"
  shift 3
  local out="$tmp/$name"
  mkdir -p "$out"
  (cd "$out" && hide_trees_and_run "$prefix/usr/bin/hov_scenario" "$prefix/usr/share/hov_ftc/scenarios/a_qpso_mpc_hybrid.yaml" \
     --csv "$out/in_process.csv" >"$out/in_process.txt" 2>&1) || fail "$name: the in-process runner failed: $(tail -3 "$out/in_process.txt")"
  (cd "$out" && hide_trees_and_run "$prefix/usr/bin/hov_launch" "$stack" --domain "$domain" --log-level warn \
     --arg "monitor=--csv=$out/stack.csv" "$@" >"$out/stack.txt" 2>&1)
  local st=$?
  [ "$st" = 0 ] || { fail "$name: hov_launch exit $st"; tail -20 "$out/stack.txt"; return; }
  local started
  started="$(grep -c "^launch *| started " "$out/stack.txt")"
  [ "$started" -ge 7 ] || fail "$name: $started components started, expected 7"
  if grep "^launch *| started " "$out/stack.txt" | grep -qF -e "$source_dir" -e "$build"; then
    fail "$name: a command line names the source or build tree"
  fi
  grep "^launch *| started vehicle" "$out/stack.txt" | grep -qF "$prefix/usr/bin/hov_vehicle --scenario $prefix/usr/share/hov_ftc/" ||
    fail "$name: the vehicle did not run from $prefix/usr: $(grep 'started vehicle' "$out/stack.txt")"
  local steps
  steps=$(($(wc -l <"$out/in_process.csv") - 1))
  if cmp -s <(trajectory "$out/stack.csv") <(trajectory "$out/in_process.csv"); then
    ok "$name: $steps steps identical to the in-process run (every CSV value but the solve times)"
  else
    fail "$name: the trajectory differs from the in-process run"
    diff <(trajectory "$out/stack.csv") <(trajectory "$out/in_process.csv") | head -5
  fi
  [ "$steps" = 2000 ] || fail "$name: $steps steps, expected 2000 (200 s at 10 Hz)"
  if cmp -s <(metrics_table "$out/stack.txt") <(metrics_table "$out/in_process.txt"); then
    ok "$name: the monitor's metrics table equals the runner's ($(grep '^after fault' "$out/in_process.txt" | tr -s ' '))"
  else
    fail "$name: the metrics tables differ"
    diff <(metrics_table "$out/stack.txt") <(metrics_table "$out/in_process.txt") | head -10
  fi
}

# systemd-analyze verify on every unit in $1 (and the unit files' content checks $2...: grep -F lines).
verify_units() {
  local dir="$1" f
  shift
  local units=("$dir"/*/hov-*)
  [ -f "${units[0]}" ] || { fail "no units in $dir"; return; }
  if systemd-analyze verify "${units[@]}" >"$tmp/verify.txt" 2>&1 && [ ! -s "$tmp/verify.txt" ]; then
    ok "systemd-analyze verify: ${#units[@]} units of $(basename "$dir") pass"
  else
    fail "systemd-analyze verify on $(basename "$dir"):"
    cat "$tmp/verify.txt"
  fi
  for f in "$@"; do
    grep -rqxF -- "${f#*:}" "$dir/${f%%:*}" || fail "$(basename "$dir"): ${f%%:*} has no line '${f#*:}'"
  done
}

# The stack of $1 with its relative paths made absolute into the data directory $2 and, for test
# hosts, their prefix and subnet replaced (an operator's own stack file in /etc/hov, say).
site_stack() {
  sed -e "s|\.\./|$2/|g" -e "s|netns: hovh|netns: hpk|g" -e "s|address: 10\.77\.0\.|address: 10.77.98.|g" "$1"
}

case_build() {
  rm -rf "$pkg_dir"
  mkdir -p "$pkg_dir"
  if ! cpack --config "$build/CPackConfig.cmake" -G DEB -B "$pkg_dir" >"$tmp/cpack.txt" 2>&1; then
    fail "cpack -G DEB:"; cat "$tmp/cpack.txt"; finish
  fi
  rm -rf "$pkg_dir/_CPack_Packages"
  local version deb
  version="$(sed -n 's/^CMAKE_PROJECT_VERSION:STATIC=//p' "$build/CMakeCache.txt")"
  deb="$pkg_dir/hov-ftc_${version}_$(dpkg --print-architecture).deb"
  [ -f "$deb" ] || { fail "expected $deb, got: $(ls "$pkg_dir")"; finish; }
  ok "cpack -G DEB made $(basename "$deb") ($(($(stat -c %s "$deb") / 1024)) KiB)"
  dpkg-deb --info "$deb" >"$tmp/info.txt"
  local field
  field() { sed -n "s/^ $1: //p" "$tmp/info.txt"; }
  [ "$(field Package)" = hov-ftc ] || fail "Package: $(field Package)"
  [ "$(field Version)" = "$version" ] || fail "Version: $(field Version), expected the project's $version"
  local depends
  depends="$(field Depends)"
  echo "     Depends: $depends"
  for lib in libfastrtps2.9 libfastcdr1 libyaml-cpp0.7 libzstd1 openssl; do
    grep -qE "(^|, )$lib( |,|$)" <<<"$depends" || fail "Depends lacks $lib: $depends"
  done
  # dpkg-shlibdeps' own lines, with the versions of this machine's libraries, e.g. libfastrtps2.9 (>= 2.9.1+ds).
  grep -qE "libfastrtps2\.9 \(>= [0-9]" <<<"$depends" || fail "Depends does not look computed by dpkg-shlibdeps: $depends"
  local members
  members="$(dpkg-deb --ctrl-tarfile "$deb" | tar -t | sed 's|^\./||' | grep -v '^$' | sort | paste -sd' ')"
  [ "$members" = "control md5sums" ] && ok "control archive: control and md5sums only (no maintainer scripts)" ||
    fail "control archive has more than control and md5sums: $members"

  dpkg-deb --contents "$deb" | awk '{print $NF}' | sed 's|^\./|/|' >"$tmp/contents.txt"
  local p missing=0
  while IFS= read -r p; do
    grep -qxF "/usr/bin/$p" "$tmp/contents.txt" || { fail "program missing: /usr/bin/$p"; missing=1; }
  done < <(expected_programs)
  [ "$missing" = 0 ] && ok "all $(expected_programs | wc -l) programs in /usr/bin"
  local tests_in_bin
  tests_in_bin="$(grep -E '^/usr/bin/.' "$tmp/contents.txt" | grep -vE '^/usr/bin/hov_[a-z_]+$' | paste -sd' ')"
  [ -z "$tests_in_bin" ] || fail "/usr/bin holds more than the hov_ programs: $tests_in_bin"
  if grep -E '\.pem$|/security/local' "$tmp/contents.txt"; then fail "the package holds a PKI (security/local or a .pem)"; fi
  mkdir -p "$tmp/x"
  dpkg-deb -x "$deb" "$tmp/x"
  # The deployable files are deploy/ (less a site's PKI) and the IDL.
  if diff -r --exclude=local "$source_dir/deploy" "$tmp/x/usr/share/hov_ftc" 2>&1 | grep -v "^Only in $tmp/x/usr/share/hov_ftc: idl$" >"$tmp/diff.txt" &&
     [ -s "$tmp/diff.txt" ]; then
    fail "share/hov_ftc differs from deploy/:"; head "$tmp/diff.txt"
  else
    ok "share/hov_ftc equals deploy/ ($(find "$tmp/x/usr/share/hov_ftc" -type f | wc -l) files, with idl/)"
  fi
  cmp -s "$source_dir/idl/hov_msgs.idl" "$tmp/x/usr/share/hov_ftc/idl/hov_msgs.idl" || fail "idl/hov_msgs.idl not installed"
  [ -f "$tmp/x/usr/share/doc/hov-ftc/DEPLOYMENT.md" ] || fail "no /usr/share/doc/hov-ftc/DEPLOYMENT.md"
  # A sanitizer build's programs carry their source file names for the sanitizers' reports
  # (UBSan's and ASan's source locations): there only the other files are checked, and the runs of
  # the other cases, with the trees hidden, show that nothing is read from them.
  local leaks sanitized
  sanitized="$(grep -E '^HOV_(SANITIZE|TSAN|FUZZ):BOOL=ON$' "$build/CMakeCache.txt" | cut -d: -f1 | paste -sd' ')"
  leaks="$(grep -rlF -e "$source_dir" -e "$build" "$tmp/x" | sed "s|^$tmp/x||" |
           { if [ -n "$sanitized" ]; then grep -v '^/usr/bin/'; else cat; fi; } | paste -sd' ')"
  if [ -n "$leaks" ]; then
    fail "files naming the source or build tree: $leaks"
  elif [ -n "$sanitized" ]; then
    ok "no file but the programs names $source_dir or $build (a $sanitized build: its programs name their sources for the sanitizers' reports)"
  else
    ok "no file of the package names $source_dir or $build"
  fi
  finish
}

case_extracted() {
  local deb root="$tmp/root"
  deb="$(deb_file)"
  mkdir "$root"
  dpkg-deb -x "$deb" "$root"
  [ "$can_hide" = 1 ] && echo "     (the source and build trees are hidden by empty tmpfs mounts for every run)" ||
    echo "note: no private mount namespace here (not root, or unshare/mount refused): the source and build trees cannot be hidden; the runs have an empty environment only"
  compare_stack_with_in_process "$root" "$root/usr/share/hov_ftc/stacks/paper_a_lockstep.yaml" extracted_lockstep

  # Units from the extracted launcher: ExecStart= the extracted programs; netns, ssh, realtime.
  local rt="$tmp/realtime_stack.yaml"
  site_stack "$root/usr/share/hov_ftc/stacks/paper_a_realtime.yaml" "$root/usr/share/hov_ftc" |
    sed -e 's|^name: .*|name: rt_units|' >"$rt"
  # The allocator pinned and at SCHED_FIFO 60 with locked memory (appended to its mapping).
  sed -i -E 's|^(  - \{name: allocator,.*)\}$|\1, realtime: {cpu: 1, fifo: 60, mlockall: true}}|; t; s|^(  - name: allocator)$|\1\n    realtime: {cpu: 1, fifo: 60, mlockall: true}|' "$rt"
  grep -q "realtime: {cpu: 1" "$rt" || { fail "could not add realtime: to $rt"; cat "$rt"; }
  local units="$tmp/units_extracted"
  (cd "$tmp" && hide_trees_and_run "$root/usr/bin/hov_launch" "$rt" --emit-systemd "$units/rt" >"$tmp/emit.txt" 2>&1) ||
    { fail "--emit-systemd (realtime stack): $(cat "$tmp/emit.txt")"; }
  verify_units "$units/rt" "local/hov-rt_units-allocator.service:CPUAffinity=1" \
    "local/hov-rt_units-allocator.service:CPUSchedulingPolicy=fifo" "local/hov-rt_units-allocator.service:CPUSchedulingPriority=60" \
    "local/hov-rt_units-allocator.service:LimitMEMLOCK=infinity" "local/hov-rt_units-allocator.service:Restart=on-failure"
  grep -q "^ExecStart=$root/usr/bin/hov_allocator .*--cpu 1 --fifo 60 --mlockall" "$units/rt/local/hov-rt_units-allocator.service" ||
    fail "the allocator's ExecStart: $(grep ExecStart "$units/rt/local/hov-rt_units-allocator.service")"
  local netns="$tmp/netns_stack.yaml"
  site_stack "$root/usr/share/hov_ftc/stacks/multihost_paper_a_netns.yaml" "$root/usr/share/hov_ftc" >"$netns"
  (cd "$tmp" && hide_trees_and_run "$root/usr/bin/hov_launch" "$netns" --emit-systemd "$units/netns" >"$tmp/emit.txt" 2>&1) ||
    fail "--emit-systemd (netns stack): $(cat "$tmp/emit.txt")"
  verify_units "$units/netns" "vehicle_pc/hov-multihost_paper_a_netns-vehicle.service:NetworkNamespacePath=/run/netns/hpk1"
  # The two-computer site stack secured with a PKI made by the extracted hov_pki (its policy found
  # in the extracted share/hov_ftc), the ssh host's units included (same install paths on both).
  (hide_trees_and_run "$root/usr/bin/hov_pki" init "$tmp/pki" --domains "$domain" >"$tmp/pki.txt" 2>&1) ||
    fail "the extracted hov_pki init: $(tail -3 "$tmp/pki.txt")"
  grep -qF "$root/usr/share/hov_ftc/security/policy.yaml" <<<"$(hide_trees_and_run "$root/usr/bin/hov_pki" init --help)" ||
    fail "the extracted hov_pki's default policy is not the extracted one"
  local site="$tmp/site_stack.yaml"
  site_stack "$root/usr/share/hov_ftc/stacks/site_two_computers.yaml" "$root/usr/share/hov_ftc" >"$site"
  (cd "$tmp" && hide_trees_and_run "$root/usr/bin/hov_launch" "$site" --security "$tmp/pki" --emit-systemd "$units/site" \
     >"$tmp/emit.txt" 2>&1) || fail "--emit-systemd (site stack): $(cat "$tmp/emit.txt")"
  verify_units "$units/site"
  grep -q "^ExecStart=$root/usr/bin/hov_allocator .*--security $tmp/pki/identities/allocator" \
    "$units/site/vehicle_pc/hov-site_two_computers-allocator.service" || fail "the ssh host's allocator unit"
  finish
}

case_installed() {
  if [ "$(id -u)" != 0 ]; then
    echo "skip: installing into a throw-away root (overlay mounts) and making test hosts (network namespaces) need root"
    exit 77
  fi
  mkdir -p "$tmp/probe/upper" "$tmp/probe/work" "$tmp/probe/lower" "$tmp/probe/merged"
  if ! unshare --mount -- mount -t overlay probe -o "lowerdir=$tmp/probe/lower,upperdir=$tmp/probe/upper,workdir=$tmp/probe/work" \
       "$tmp/probe/merged" >"$tmp/probe.txt" 2>&1; then
    echo "skip: no overlay mount in a private mount namespace here, so no throw-away root: $(cat "$tmp/probe.txt")"
    exit 77
  fi
  local deb
  deb="$(deb_file)"
  mkdir -p "$tmp"/{usr,var}/{upper,work}
  cp "$deb" "$tmp/"
  cat >"$tmp/inside.sh" <<'EOF'
# Runs in the private mount namespace: /usr and /var are overlays, so whatever is installed here
# is gone when the namespace ends.
set -u
for d in usr var; do
  mount -t overlay "throwaway-$d" -o "lowerdir=/$d,upperdir=$T/$d/upper,workdir=$T/$d/work" "/$d" || { echo "FAIL: overlay on /$d"; exit 99; }
done
export DEBIAN_FRONTEND=noninteractive
if ! apt-get install -y -q --no-install-recommends "$T/$(basename "$DEB")" >"$T/apt.txt" 2>&1; then
  echo "FAIL: apt-get install:"; tail -20 "$T/apt.txt"; exit 99
fi
echo "ok   apt-get install ./$(basename "$DEB"): $(dpkg-query -W -f='${Package} ${Version} ${Status}' hov-ftc)"
bash "$SCRIPT" "$BUILD" "$SOURCE" "$DOMAIN" installed_inside
st=$?
dpkg -r hov-ftc >"$T/remove.txt" 2>&1 || { echo "FAIL: dpkg -r hov-ftc: $(tail -3 "$T/remove.txt")"; st=1; }
left="$(ls -d /usr/share/hov_ftc /usr/share/doc/hov-ftc /usr/bin/hov_* 2>/dev/null | paste -sd' ')"
[ -z "$left" ] && echo "ok   dpkg -r hov-ftc leaves nothing" || { echo "FAIL: left after dpkg -r: $left"; st=1; }
exit "$st"
EOF
  T="$tmp" DEB="$deb" SCRIPT="$(readlink -f "${BASH_SOURCE[0]}")" BUILD="$build" SOURCE="$source_dir" DOMAIN="$domain" \
    unshare --mount -- bash "$tmp/inside.sh"
  local st=$?
  [ -e /usr/share/hov_ftc ] && fail "the package is visible outside the throw-away root"
  [ "$st" = 0 ] || fail "the installed case failed (exit $st)"
  finish
}

# Inside case_installed's namespace: everything from /usr as installed.
case_installed_inside() {
  [ -x /usr/bin/hov_launch ] || { fail "/usr/bin/hov_launch not installed"; finish; }
  local hosts=/usr/share/hov_ftc/netns/test_hosts.sh
  cleanups+=("bash $hosts down hpk")
  bash "$hosts" up 3 hpk 10.77.98 >"$tmp/hosts.txt" 2>&1 || { fail "test hosts: $(cat "$tmp/hosts.txt")"; finish; }
  local site="$tmp/site_netns.yaml"
  site_stack /usr/share/hov_ftc/stacks/multihost_paper_a_netns.yaml /usr/share/hov_ftc >"$site"
  compare_stack_with_in_process "" "$site" installed_three_hosts
  grep -q "^launch *| started vehicle (pid [0-9]*): /usr/sbin/ip netns exec hpk1 /usr/bin/hov_vehicle\|^launch *| started vehicle (pid [0-9]*): [^ ]*ip netns exec hpk1 /usr/bin/hov_vehicle" \
    "$tmp/installed_three_hosts/stack.txt" || fail "the vehicle did not run on test host hpk1 from /usr/bin"
  grep -q "discovery_server_0 (pid" "$tmp/installed_three_hosts/stack.txt" ||
    fail "no discovery server started (the stack's fast-discovery-server)"
  local units="$tmp/units_installed"
  (cd "$tmp" && hide_trees_and_run /usr/bin/hov_launch "$site" --emit-systemd "$units" >"$tmp/emit.txt" 2>&1) ||
    fail "--emit-systemd: $(cat "$tmp/emit.txt")"
  verify_units "$units" "control_pc/hov-multihost_paper_a_netns-allocator.service:NetworkNamespacePath=/run/netns/hpk2"
  grep -q "^ExecStart=/usr/bin/hov_allocator --scenario /usr/share/hov_ftc/scenarios/a_qpso_mpc_hybrid.yaml --config /usr/share/hov_ftc/config/allocator.yaml" \
    "$units/control_pc/hov-multihost_paper_a_netns-allocator.service" || fail "the allocator's unit does not run the installed files"
  finish
}

case "$case_name" in
  build) case_build ;;
  extracted) case_extracted ;;
  installed) case_installed ;;
  installed_inside) case_installed_inside ;;
  *) echo "unknown case '$case_name' (build, extracted, installed)"; exit 2 ;;
esac
