#!/usr/bin/env bash
# Window smoke test: start `dvk run` in a real window under Xvfb, type into it, take the
# window's own screenshot (F10) and compare it with the headless screenshot of the same
# program and keystrokes. Also reports the window's CPU use at real speed.
# Needs xvfb-run and xdotool (apt-get install xvfb xdotool). Usage: tools/window-smoke.sh [DVK]
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
dvk=$(realpath "${1:-$here/../target/release/dvk}")
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
cd "$work"
"$dvk" asm "$here/echo.mac" -o echo.lda --format lda
export DVK=$dvk
xvfb-run -a -s "-screen 0 1024x768x24" bash -c '
  set -euo pipefail
  "$DVK" run --no-rom --lda echo.lda --scale 1 & pid=$!
  for i in $(seq 50); do
    wid=$(xdotool search --name "DVK-3" 2>/dev/null | head -1 || true)
    [ -n "$wid" ] && break
    sleep 0.1
  done
  [ -n "$wid" ] || { echo "window-smoke: no window appeared"; kill $pid; exit 1; }
  xdotool windowfocus --sync "$wid" 2>/dev/null || true
  for k in h e l l o space w o r l d; do
    xdotool keydown $k; sleep 0.08; xdotool keyup $k; sleep 0.08
  done
  sleep 0.5
  xdotool keydown F10; sleep 0.1; xdotool keyup F10; sleep 0.5
  # CPU use over 5 s at real speed.
  t0=$(awk "{print \$14+\$15}" /proc/$pid/stat); sleep 5
  t1=$(awk "{print \$14+\$15}" /proc/$pid/stat)
  hz=$(getconf CLK_TCK)
  echo "window-smoke: CPU use at real speed: $(( (t1 - t0) * 100 / (5 * hz) ))% of one core"
  kill $pid; wait $pid 2>/dev/null || true
'
[ -f dvk-001.png ] || { echo "window-smoke: F10 wrote no screenshot"; exit 1; }
"$dvk" run --headless --no-rom --lda echo.lda --type "hello world" --max-cycles 20000000 \
  --screenshot headless.png > /dev/null || true
if cmp -s dvk-001.png headless.png; then
  echo "window-smoke: window picture equals the headless picture: passed"
else
  echo "window-smoke: window and headless pictures differ"
  cp dvk-001.png /tmp/window-smoke-window.png; cp headless.png /tmp/window-smoke-headless.png
  echo "window-smoke: kept /tmp/window-smoke-window.png and /tmp/window-smoke-headless.png"
  exit 1
fi
