#!/usr/bin/env bash
# `masonry view` bad input (issue 17), through the binary: a folder with nothing to view → exit 3,
# a non-local address → exit 3, a port in use → exit 4, each with one line naming the problem and,
# for --export, no file written; then a malformed collapse.glb opened in the browser must show the
# glTF loader's error on the page (viewer_check.js --expect-error), not a blank canvas.
# usage: view_cli.sh MASONRY WORKDIR
set -uo pipefail
masonry="$1" work="$2"
here="$(cd "$(dirname "$0")" && pwd)"
rm -rf "$work" && mkdir -p "$work/empty" "$work/bad"
fail=0
expect() {  # expect CODE TEXT -- command...
  local code="$1" text="$2"; shift 3
  local err; err="$("$@" 2>&1 > /dev/null)"; local rc=$?
  if [ "$rc" -ne "$code" ] || ! grep -q -- "$text" <<< "$err" || [ "$(wc -l <<< "$err")" -ne 1 ]; then
    echo "FAIL: $* → exit $rc (expected $code), stderr: $err"; fail=1
  else
    echo "ok: $* → exit $rc: $err"
  fi
}
echo '{"scene": "x"}' > "$work/empty/report.json"
expect 3 "nothing to view" -- "$masonry" view "$work/empty" --port 0
expect 3 "nothing to view" -- "$masonry" view "$work/empty" --export "$work/empty.html"
[ -e "$work/empty.html" ] && { echo "FAIL: --export wrote a file for a folder with nothing to view"; fail=1; }
expect 3 "not a folder" -- "$masonry" view "$work/missing" --port 0
printf 'glTF\002\000\000\000garbage' > "$work/bad/collapse.glb"
expect 3 "127.0.0.1" -- "$masonry" view "$work/bad" --address 0.0.0.0
# a port in use: hold one with a first server, then ask for the same
"$masonry" view "$work/bad" --port 0 > "$work/first.out" 2>&1 &
first=$!
for _ in $(seq 50); do grep -q http "$work/first.out" && break; sleep 0.1; done
port="$(grep -o '127.0.0.1:[0-9]*' "$work/first.out" | head -1 | cut -d: -f2)"
if [ -z "$port" ]; then echo "FAIL: the first server printed no URL: $(cat "$work/first.out")"; fail=1
else expect 4 "in use" -- "$masonry" view "$work/bad" --port "$port"; fi
kill "$first" 2> /dev/null; wait "$first" 2> /dev/null
# the malformed GLB in the browser: the loader's error on the page
node "$here/viewer_check.js" "$masonry" "$work/bad" --expect-error "glTF loader" --fps-seconds 0
rc=$?
[ $rc -eq 77 ] && exit 77
[ $rc -ne 0 ] && { echo "FAIL: the page did not show the loader's error"; fail=1; }
exit $fail
