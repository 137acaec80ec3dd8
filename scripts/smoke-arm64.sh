#!/usr/bin/env bash
# Smoke test of the arm64 binaries under qemu-user (docs/arm64.md): emulated aarch64 userspace on
# this machine, with the arm64 Debian libraries of the sysroot; it proves that the cross build links,
# loads and runs the real code paths on aarch64, not that a device's GPU, display or GPIO work.
#
# Usage: scripts/smoke-arm64.sh [BUILD_DIR [SYSROOT]]   (defaults build/cross-arm64, build/sysroot-arm64)
# Environment: QEMU (default qemu-aarch64), SMOKE_RENDER=0 skips the llvmpipe frames,
# SMOKE_RENDER_TIMEOUT (seconds, default 900) bounds them.
# Every step prints its output and its wall time; the script fails on the first failed check.
set -euo pipefail
cd "$(dirname "$0")/.."
build=${1:-build/cross-arm64}
sysroot=$(cd "${2:-build/sysroot-arm64}" && pwd)
qemu=${QEMU:-qemu-aarch64}
out=build/smoke-arm64
mkdir -p "$out"

dbtool=$build/dbtool/tool/signcom-dbtool
player=$build/player/app/signcom-player
report=$build/player/latency/signcom-latency-report
pack=$out/sample.scpk

# The guest's dynamic loader, libraries, Mesa drivers and glvnd's vendor files are all looked up in
# the sysroot first (qemu -L), then on the host.
run() { "$qemu" -L "$sysroot" "$@"; }

total_start=$(date +%s.%N)
step_start=0
step() {
  step_start=$(date +%s.%N)
  echo
  echo "== $*"
}
since() { awk -v a="$1" -v b="$(date +%s.%N)" 'BEGIN { printf "%.1f", b - a }'; }
took() { echo "-- $(since "$step_start") s"; }
fail() {
  echo "smoke-arm64: FAILED: $*" >&2
  exit 1
}
command -v "$qemu" >/dev/null || fail "$qemu not found (scripts/install-deps.sh arm64 installs qemu-user)"
echo "smoke-arm64: $($qemu --version | head -1); sysroot $sysroot"

step "file: the binaries are aarch64 executables"
for b in "$dbtool" "$player" "$report"; do
  [ -x "$b" ] || fail "$b was not built"
  desc=$(file -b "$b")
  echo "$(basename "$b"): $desc"
  case "$desc" in
    *"ARM aarch64"*) ;;
    *) fail "$b is not an aarch64 executable" ;;
  esac
done
# The player was built with the renderer and its display backends: it links EGL, GLESv2, X11, GBM.
needed=$(aarch64-linux-gnu-readelf -d "$player" | sed -n 's/.*(NEEDED).*\[\(.*\)\]/\1/p' | tr '\n' ' ')
echo "signcom-player needs: $needed"
for lib in libEGL.so.1 libGLESv2.so.2 libX11.so.6 libgbm.so.1 libdrm.so.2 libgpiod.so.2; do
  grep -q "$lib" <<<"$needed" || fail "signcom-player does not link $lib"
done
took

step "signcom-dbtool pack assets/corpus/corpus.toml -o $pack"
run "$dbtool" pack assets/corpus/corpus.toml -o "$pack"
took

step "signcom-dbtool info $pack"
run "$dbtool" info "$pack"
took

step "signcom-dbtool query $pack --gloss COCKTAIL"
q=$(run "$dbtool" query "$pack" --gloss COCKTAIL --json)
n=$(grep -c '"motion_id"' <<<"$q" || true)
run "$dbtool" query "$pack" --gloss COCKTAIL
[ "$n" -gt 0 ] || fail "query found no COCKTAIL instance"
echo "(--json: $n instances)"
took

step "signcom-dbtool verify $pack --manifest assets/corpus/corpus.toml"
run "$dbtool" verify "$pack" --manifest assets/corpus/corpus.toml
took

# The first sentence of story 1, as demo.sh says it.
story1=$(sed -e 's/#.*//' assets/stories/cocktail.txt | grep -v '^[[:space:]]*$' | head -1)

# check_stats FILE MIN_RENDERED: frames > 0 and underruns == 0 in the player's --stats-json.
check_stats() {
  python3 - "$1" "$2" <<'EOF'
import json, sys
s = json.load(open(sys.argv[1]))
keys = ("frames", "rendered_frames", "underruns", "frame_ms_p50", "frame_ms_p99", "anim_us_p50",
        "anim_us_p99", "render_cpu_us_p50", "render_cpu_us_p99", "resident_bytes_max")
print("  " + ", ".join(f"{k} {s[k]}" for k in keys if k in s))
if not s.get("frames", 0) > 0:
    sys.exit("frames is %r, expected > 0" % s.get("frames"))
if s.get("underruns", -1) != 0:
    sys.exit("underruns is %r, expected 0" % s.get("underruns"))
if s.get("rendered_frames", 0) < int(sys.argv[2]):
    sys.exit("rendered_frames is %r, expected >= %s" % (s.get("rendered_frames"), sys.argv[2]))
EOF
}

step "signcom-player --pack $pack --say \"$story1\" --display none --stats-json $out/none-stats.json"
run "$player" --pack "$pack" --say "$story1" --display none --stats-json "$out/none-stats.json" \
  --plan-json "$out/none-plan.json"
check_stats "$out/none-stats.json" 0 || fail "player --display none: bad stats"
took

step "signcom-latency-report tests/data/latency/sim_probe.ndjson --json --png $out/latency.png"
run "$report" tests/data/latency/sim_probe.ndjson --png "$out/latency.png" | head -20
run "$report" tests/data/latency/sim_probe.ndjson --json >"$out/latency.json"
python3 -c "import json,sys; j=json.load(open(sys.argv[1])); print('  stages:', ', '.join(f'{k} n={v[\"n\"]}' for k,v in j['stages'].items()))" \
  "$out/latency.json" || fail "latency-report --json is not JSON with stages"
[ -s "$out/latency.png" ] || fail "latency-report wrote no PNG"
took

if [ "${SMOKE_RENDER:-1}" = "0" ]; then
  echo
  echo "== headless frames: skipped (SMOKE_RENDER=0)"
else
  # Two seconds of story 1, 160x120 at 25 fps, through EGL surfaceless + GLES 3 on Mesa's llvmpipe
  # (arm64 Mesa of the sysroot; its JIT emits aarch64 code that qemu translates in turn). The first
  # frame compiles the shaders, which takes longer than the default 5 s watchdog under emulation.
  # -R 3G: qemu-user otherwise spreads the guest's mappings more than 4 GiB apart, and LLVM 15's
  # MCJIT (RuntimeDyld) then truncates the ADRP relocations from a shader's code to its constants
  # without a word: the shader loads from an unmapped page and the player dies of SIGSEGV. Inside a
  # 3 GiB guest address space every pair of mappings is in ADRP's +-4 GiB range.
  frames_s=${SMOKE_RENDER_SECONDS:-2}
  step "signcom-player --display headless --size 160x120 --fps 25 --duration $frames_s --out $out/story1.y4m (llvmpipe)"
  export LIBGL_ALWAYS_SOFTWARE=1 GALLIUM_DRIVER=llvmpipe EGL_PLATFORM=surfaceless
  export LIBGL_DRIVERS_PATH="$sysroot/usr/lib/aarch64-linux-gnu/dri"
  export __EGL_VENDOR_LIBRARY_DIRS="$sysroot/usr/share/glvnd/egl_vendor.d"
  rm -f "$out/story1.y4m" "$out/story1.png"
  timeout "${SMOKE_RENDER_TIMEOUT:-900}" "$qemu" -R 3G -L "$sysroot" "$player" --pack "$pack" --say "$story1" \
    --display headless --size 160x120 --fps 25 --duration "$frames_s" --avatar assets/avatar/signer.glb \
    --camera upper_body --watchdog-timeout 300 --out "$out/story1.y4m" --snapshot-at 1.0 "$out/story1.png" \
    --stats-json "$out/headless-stats.json" || fail "player --display headless failed or timed out"
  check_stats "$out/headless-stats.json" 1 || fail "player --display headless: bad stats"
  # The y4m holds as many frames as were rendered, and the snapshot is not one flat colour.
  python3 - "$out/story1.y4m" "$out/headless-stats.json" <<'EOF' || fail "headless frames: bad output"
import json, sys
data = open(sys.argv[1], "rb").read()
header, _, rest = data.partition(b"\n")
if not header.startswith(b"YUV4MPEG2 "):
    sys.exit("not a y4m file")
fields = {f[:1]: f[1:] for f in header.split()[1:]}
w, h = int(fields[b"W"]), int(fields[b"H"])
frames = rest.count(b"FRAME")
stats = json.load(open(sys.argv[2]))
first = rest[rest.index(b"\n") + 1:][: w * h]
levels = len(set(first))
print(f"  y4m {w}x{h}, {frames} frames, first frame's luma has {levels} distinct levels")
if frames != stats["rendered_frames"]:
    sys.exit(f"y4m has {frames} frames, stats say {stats['rendered_frames']}")
if levels < 8:
    sys.exit("the first frame is (nearly) flat: nothing was drawn")
EOF
  [ -s "$out/story1.png" ] || fail "no snapshot PNG"
  took
fi

echo
echo "smoke-arm64: all steps passed in $(since "$total_start") s (qemu-user, emulated aarch64 userspace)"
