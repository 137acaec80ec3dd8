#!/usr/bin/env bash
# `make package-check` (docs/kiosk.md "Checking the package"): builds the Debian package, installs it
# on this machine with dpkg -i (root needed), lists its contents, runs the installed binaries
# (--print-config against /etc/signcom/player.toml, dbtool info on the default pack, the player on a
# short --say with --display none and headless from a directory without the sources), verifies the
# installed units with systemd-analyze (verify and an offline security report), then removes and
# purges the package and checks that nothing it brought is left (files, units' links, user, group).
# Usage: scripts/package-check.sh [--build-only] [BUILD_DIR]   (default build/package; JOBS cores)
# --build-only: stop after building the .deb (make package). A new BUILD_DIR is configured Release,
# prefix /usr, without tests and benchmarks; an existing one keeps its other settings.
set -euo pipefail
cd "$(dirname "$0")/.."
build_only=no
if [ "${1:-}" = --build-only ]; then build_only=yes; shift; fi
build=${1:-build/package}
jobs=${JOBS:-$(nproc)}
start=$(date +%s.%N)
step() { printf '\n== %s (%s s)\n' "$*" "$(awk -v a="$start" -v b="$(date +%s.%N)" 'BEGIN { printf "%.1f", b - a }')"; }
fail() { echo "package-check: FAIL: $*" >&2; exit 1; }

if [ "$build_only" = no ] && [ "$(id -u)" -ne 0 ]; then fail "dpkg -i needs root"; fi
bash scripts/install-deps.sh
bash scripts/install-deps.sh package

step "build the package in $build"
launcher=()
if command -v ccache >/dev/null; then
  launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache -DCMAKE_C_COMPILER_LAUNCHER=ccache)
fi
fresh=()
if [ ! -f "$build/CMakeCache.txt" ]; then fresh=(-G Ninja -DSIGNCOM_BUILD_TESTS=OFF -DSIGNCOM_BUILD_BENCH=OFF); fi
cmake -S . -B "$build" "${fresh[@]}" -DCMAKE_BUILD_TYPE=Release -DCMAKE_INSTALL_PREFIX=/usr -DSIGNCOM_WERROR=ON \
  "${launcher[@]}" >/dev/null
rm -f "$build"/signcom-player_*.deb
cmake --build "$build" -j "$jobs" --target package | tail -n 3
deb=$(ls "$build"/signcom-player_*.deb)
echo "package: $deb ($(stat -c %s "$deb") bytes)"
dpkg-deb -f "$deb" Package Version Architecture Depends Recommends
if [ "$build_only" = yes ]; then exit 0; fi

if dpkg-query -W -f='${Status}' signcom-player 2>/dev/null | grep -q installed; then
  echo "package-check: signcom-player was installed before the check: purging it first"
  dpkg --purge signcom-player >/dev/null
fi
missing_groups=()
for g in video render gpio; do getent group "$g" >/dev/null || missing_groups+=("$g"); done
getent passwd signcom >/dev/null && fail "a user signcom exists before the install"

work=$(mktemp -d /tmp/signcom-package-check.XXXXXX)
cleanup() {
  if dpkg-query -W -f='${Status}' signcom-player 2>/dev/null | grep -q installed; then
    echo "package-check: purging signcom-player after a failure" >&2
    dpkg --purge signcom-player >/dev/null 2>&1 || true
  fi
  rm -rf "$work"
}
trap cleanup EXIT

step "dpkg -c (contents)"
dpkg-deb -c "$deb"
dpkg-deb -c "$deb" | awk '{print $6}' | sed -e 's|^\./|/|' -e 's|/$||' | grep -v '^$' > "$work/files"

step "dpkg -i"
dpkg -i "$deb"
getent passwd signcom >/dev/null || fail "postinst did not create the user signcom"
for g in video render gpio; do getent group "$g" >/dev/null || fail "postinst did not create the group $g"; done
[ -L /etc/systemd/system/sockets.target.wants/signcom-player.socket ] || fail "signcom-player.socket is not enabled"
echo "user: $(getent passwd signcom); groups: $(id -nG signcom)"

cd "$work"  # nothing of the source tree is visible from here: the installed defaults must do
step "signcom-player --print-config"
signcom-player --print-config > print.toml
cat print.toml
cmp print.toml /etc/signcom/player.toml || fail "--print-config differs from /etc/signcom/player.toml"
signcom-player --config /etc/signcom/player.toml --fps 30 --print-config > print30.toml
grep -qx 'fps = 30.0' print30.toml || fail "--fps over --config is not in --print-config"
echo "--print-config == /etc/signcom/player.toml; --config with --fps 30 reads back fps = 30.0"

step "signcom-dbtool info /usr/share/signcom/default.scpk"
signcom-dbtool info /usr/share/signcom/default.scpk

step "signcom-player --display none --say 'MOI AMI' (no --pack: the installed default pack)"
signcom-player --display none --say "MOI AMI" --stats-json stats.json
grep -q '"underruns": 0' stats.json || fail "underruns in the installed player's run"

step "signcom-player --display headless (the installed avatar; llvmpipe)"
LIBGL_ALWAYS_SOFTWARE=1 signcom-player --display headless --size 160x120 --say BONJOUR --duration 0.5 \
  --snapshot-at 0.25 snap.png
[ -s snap.png ] || fail "no snapshot from the headless run"

step "the service's command line as user signcom under socket activation (systemd-socket-activate)"
# The unit's ExecStart, run as the service's user and SupplementaryGroups, with an inherited
# listening socket (LISTEN_FDS),
# NOTIFY_SOCKET and WATCHDOG_USEC as systemd would set them; a client says two glosses. The client
# runs as root, so its uid is allowed with one more flag (docs/kiosk.md "Connecting a recognizer").
chmod 755 "$work"
exec_start=$(sed -n 's/^ExecStart=//p' /usr/lib/systemd/system/signcom-player.service)
read -r -a cmdline <<< "$exec_start"
groups=$(sed -n 's/^SupplementaryGroups=//p' /usr/lib/systemd/system/signcom-player.service | tr ' ' ',')
socat -u UNIX-RECV:"$work/notify.sock",mode=0777 - > notify.txt &
notify_pid=$!
sleep 0.3
systemd-socket-activate -l "$work/player.sock" -E NOTIFY_SOCKET="$work/notify.sock" -E WATCHDOG_USEC=1000000 \
  setpriv --reuid=signcom --regid=signcom --groups="$groups" "${cmdline[@]}" --duration 4 --socket-allow-uid 0 \
  > activated.txt 2>&1 &
player_pid=$!
sleep 1.5
echo '{"command":"say","request_id":1,"glosses":["MOI","AMI"]}' | socat -t 2 - UNIX-CONNECT:"$work/player.sock" > client.txt
wait "$player_pid" || fail "the activated player exited $?: $(cat activated.txt)"
kill "$notify_pid" 2>/dev/null || true
wait "$notify_pid" 2>/dev/null || true
cat activated.txt
grep -q '"error":"success"' client.txt || fail "no successful reply: $(head -c 300 client.txt)"
grep -q '"event":"utterance-done"' client.txt || fail "no utterance-done event"
grep -q 'READY=1' notify.txt || fail "no READY=1 on NOTIFY_SOCKET"
grep -q 'WATCHDOG=1' notify.txt || fail "no WATCHDOG=1 on NOTIFY_SOCKET"
echo "reply success, $(grep -c '"event"' client.txt) events; notify: READY=1, $(grep -o 'WATCHDOG=1' notify.txt | wc -l) x WATCHDOG=1 (socat writes the datagrams without separators)"

step "systemd-analyze verify (installed units)"
systemd-analyze verify /usr/lib/systemd/system/signcom-player.socket /usr/lib/systemd/system/signcom-player.service
echo "systemd-analyze verify: OK"
systemd-analyze security --offline=true /usr/lib/systemd/system/signcom-player.service 2>&1 | tail -n 1
cd - >/dev/null

step "dpkg -r"
dpkg -r signcom-player
[ -f /etc/signcom/player.toml ] || fail "dpkg -r removed the conffile"
[ -e /usr/bin/signcom-player ] && fail "dpkg -r left /usr/bin/signcom-player"

step "dpkg --purge"
dpkg --purge signcom-player
left=()
while read -r f; do
  case "$f" in /etc | /usr | /usr/* | /etc/systemd*) [ -d "$f" ] && continue ;; esac
  [ -e "$f" ] || [ -L "$f" ] && left+=("$f")
done < "$work/files"
while read -r f; do left+=("$f"); done < <(find /etc /usr /var/lib /var/log /run -name '*signcom*' 2>/dev/null)
getent passwd signcom >/dev/null && left+=("user signcom")
getent group signcom >/dev/null && left+=("group signcom")
[ ${#left[@]} -eq 0 ] || fail "left after purge: ${left[*]}"
echo "nothing left (files, /etc/signcom, unit links, deb-systemd-helper state, user and group signcom)"
if [ ${#missing_groups[@]} -gt 0 ]; then
  echo "note: groups ${missing_groups[*]} were created by the postinst and are kept after purge"
fi

step "package-check: OK"
