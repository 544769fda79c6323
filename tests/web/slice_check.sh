#!/usr/bin/env bash
# Slices exported parts with Debian's PrusaSlicer CLI, as a person printing the kit would.
#
#   slice_check.sh OUT_DIR FILE.3mf|FILE.stl...
#       one line per input: "OK FILE GCODE_BYTES" or "FAIL FILE: <reason / the slicer's error>"
#       exit 0 all sliced, 1 any failed, 77 prusa-slicer (or python3) missing.
#   slice_check.sh --first-layer FILE.stl|FILE.3mf...
#       one line per object: "OK|FAIL FILE[:NAME] first_layer_mm2=A footprint_mm2=F ratio=A/F"
#       FAIL when ratio < FIRST_LAYER_MIN_RATIO (default 0.30); exit 0 / 1 / 77 as above.
#
# Printer: 0.4 mm nozzle, 1.75 mm filament, 0.2 mm layers (first layer too), bed BED_X x BED_Y
# (250 x 210) and BED_Z (210) mm high, slicer defaults otherwise (3 perimeters, 20 % infill, skirt,
# no support, no brim). An STL is a single part: the slicer arranges (centres) it on the bed and
# fails with "Objects could not fit on the bed" when it cannot. A 3MF is a plate: it is sliced with
# --dont-arrange so its layout is kept, and its objects' extents (prusa-slicer --info) must lie on
# the bed; PrusaSlicer 2.5's CLI does not check that itself (it writes G-code off the bed), so this
# script does, before slicing, and checks the extruding moves of the written G-code too.
# No display is needed (DISPLAY is unset for the slicer). SLICE_TIMEOUT (300 s) bounds each run.
set -uo pipefail

here="$(cd "$(dirname "$0")" && pwd)"
slicer="${PRUSA_SLICER:-prusa-slicer}"
BED_X="${BED_X:-250}" BED_Y="${BED_Y:-210}" BED_Z="${BED_Z:-210}"
MIN_RATIO="${FIRST_LAYER_MIN_RATIO:-0.30}"
TIMEOUT="${SLICE_TIMEOUT:-300}"

usage() {
  echo "usage: slice_check.sh OUT_DIR FILE.3mf|FILE.stl...   |   slice_check.sh --first-layer FILE.stl|FILE.3mf..." >&2
  exit 2
}
[ $# -ge 2 ] || usage
command -v "$slicer" > /dev/null 2>&1 || { echo "SKIP: no $slicer (apt-get install --no-install-recommends prusa-slicer)" >&2; exit 77; }
command -v python3 > /dev/null 2>&1 || { echo "SKIP: no python3" >&2; exit 77; }
metrics=(python3 "$here/slice_metrics.py")

cfg=(--loglevel 1 --nozzle-diameter 0.4 --filament-diameter 1.75 --layer-height 0.2 --first-layer-height 0.2
     --bed-shape "0x0,${BED_X}x0,${BED_X}x${BED_Y},0x${BED_Y}" --max-print-height "$BED_Z" --gcode-label-objects)

# slice IN OUT.gcode LOG: runs the slicer headless; placement flags by file type
slice() {
  local in="$1" out="$2" log="$3" place=()
  case "${in,,}" in *.3mf) place=(--dont-arrange) ;; esac
  # in a subshell with its stderr dropped, so that an abort (the slicer throws on "could not fit")
  # is not announced by this shell
  ( env -u DISPLAY -u WAYLAND_DISPLAY timeout "$TIMEOUT" "$slicer" "${cfg[@]}" "${place[@]}" --export-gcode "$in" --output "$out" > "$log" 2>&1
    rc=$?; exit $rc ) 2> /dev/null
}

# slicer_error LOG RC: the slicer's own message, without its log lines, progress and qhull chatter
slicer_error() {
  local msg
  msg="$(grep -v -E '^\[[0-9]{4}-|^[0-9]+ => |^$|[Qq]hull|^The initial hull|^Is the input|^produce a wide|^last coordinate|^See .Limitations|^terminate called' "$1" \
         | sed -E 's/^ *what\(\): *//' | tr '\n' ' ' | sed -E 's/  +/ /g; s/ $//' | cut -c1-300)"
  [ "$2" -eq 124 ] && msg="timed out after ${TIMEOUT} s${msg:+; $msg}"
  [ -n "$msg" ] || msg="prusa-slicer exited with status $2"
  echo "$msg (exit $2)"
}

# offbed_3mf FILE: objects of a 3MF plate whose x/y extent leaves the bed (from prusa-slicer --info)
offbed_3mf() {
  env -u DISPLAY -u WAYLAND_DISPLAY timeout "$TIMEOUT" "$slicer" --loglevel 1 --info "$1" 2> /dev/null | awk -v bx="$BED_X" -v by="$BED_Y" -v bz="$BED_Z" '
    /^\[/ && !/^\[[0-9][0-9][0-9][0-9]-/ { n++ } /^min_x/ { x0[n] = $3 } /^max_x/ { x1[n] = $3 } /^min_y/ { y0[n] = $3 } /^max_y/ { y1[n] = $3 } /^size_z/ { sz[n] = $3 }
    END {
      for (i = 1; i <= n; i++)
        if (x0[i] < 0 || y0[i] < 0 || x1[i] > bx || y1[i] > by || sz[i] > bz) {
          bad++
          if (bad <= 3) s = s sprintf("%sobject %d x [%.1f, %.1f] y [%.1f, %.1f] height %.1f", (bad > 1 ? "; " : ""), i - 1, x0[i], x1[i], y0[i], y1[i], sz[i])
        }
      if (bad) printf "%d of %d objects not on the %gx%gx%g mm bed: %s%s\n", bad, n, bx, by, bz, s, (bad > 3 ? "; ..." : "")
    }'
}

# offbed_gcode GCODE: extruding moves outside the bed
offbed_gcode() {
  "${metrics[@]}" bounds "$1" | awk -v bx="$BED_X" -v by="$BED_Y" -v bz="$BED_Z" '
    { if ($1 < -0.01 || $3 < -0.01 || $2 > bx + 0.01 || $4 > by + 0.01 || $5 > bz + 0.01)
        printf "toolpaths x [%.1f, %.1f] y [%.1f, %.1f] z <= %.1f leave the %gx%gx%g mm bed\n", $1, $2, $3, $4, $5, bx, by, bz }'
}

fail=0
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT

if [ "$1" = "--first-layer" ]; then
  shift
  for in in "$@"; do
    if [ ! -f "$in" ]; then echo "FAIL $in: no such file"; fail=1; continue; fi
    g="$tmp/first_layer.gcode"; rm -f "$g"
    slice "$in" "$g" "$tmp/log"; rc=$?
    if [ $rc -ne 0 ] || [ ! -s "$g" ]; then echo "FAIL $in: $(slicer_error "$tmp/log" "$rc")"; fail=1; continue; fi
    multi=0; case "${in,,}" in *.3mf) multi=1 ;; esac
    while read -r idx name area foot low; do
      ratio="$(awk -v a="$area" -v f="$foot" 'BEGIN { printf "%.3f", (f > 0 ? a / f : 0) }')"
      verdict=OK; awk -v r="$ratio" -v m="$MIN_RATIO" 'BEGIN { exit !(r < m) }' && { verdict=FAIL; fail=1; }
      label="$in"; [ $multi -eq 1 ] && label="$in:$name"
      echo "$verdict $label first_layer_mm2=$area footprint_mm2=$foot ratio=$ratio lowest_layer_z=$low"
    done < <("${metrics[@]}" first-layer "$g" "$in")
  done
  exit $fail
fi

out_dir="$1"; shift
mkdir -p "$out_dir" || exit 2
for in in "$@"; do
  if [ ! -f "$in" ]; then echo "FAIL $in: no such file"; fail=1; continue; fi
  base="$(basename "$in")"; g="$out_dir/${base%.*}.gcode"; rm -f "$g"
  case "${in,,}" in
    *.3mf) why="$(offbed_3mf "$in")"
           if [ -n "$why" ]; then echo "FAIL $in: $why"; fail=1; continue; fi ;;
  esac
  slice "$in" "$g" "$tmp/log"; rc=$?
  if [ $rc -ne 0 ] || [ ! -s "$g" ]; then echo "FAIL $in: $(slicer_error "$tmp/log" "$rc")"; fail=1; continue; fi
  why="$(offbed_gcode "$g")"
  if [ -n "$why" ]; then echo "FAIL $in: $why"; fail=1; continue; fi
  echo "OK $in $(stat -c %s "$g")"
done
exit $fail
