#!/usr/bin/env bash
# Drives the interactive window `sddt sketch` headless: under Xvfb, xdotool presses the mouse,
# draws a loop, presses Enter, waits for the fit, presses `s` and Esc; then the saved sketch and
# model must exist and `sddt eval` must accept them. Exit 77 (CTest: skipped) without xvfb-run
# or xdotool.
#   tests/sketch_window_test.sh PATH/TO/sddt
set -u
sddt=${1:?usage: sketch_window_test.sh PATH/TO/sddt}
if ! command -v xvfb-run >/dev/null || ! command -v xdotool >/dev/null; then
  echo "sketch_window_test: skipped (xvfb-run or xdotool missing; Debian packages xvfb, xdotool)"
  exit 77
fi
if [ "${SDDT_UNDER_XVFB:-}" != 1 ]; then
  exec xvfb-run -a -s "-screen 0 1024x768x24" env SDDT_UNDER_XVFB=1 bash "$0" "$@"
fi
# The window draws without OpenGL. Under Xvfb, Qt's GLX integration would load Mesa's software
# rasteriser, whose allocations LeakSanitizer reports at exit once the driver is unloaded (a
# sanitized build's run of this test): keep Qt off GLX.
export QT_XCB_GL_INTEGRATION=none

dir=$(mktemp -d)
pid=
cleanup() {
  [ -n "$pid" ] && kill "$pid" 2>/dev/null
  rm -rf "$dir"
}
trap cleanup EXIT
fail() {
  echo "sketch_window_test: FAIL: $*"
  echo "--- sddt sketch output:"
  cat "$dir/log"
  exit 1
}
# Waits until the program's log has a line matching $1, for at most $2 seconds.
wait_for() {
  local deadline=$((SECONDS + $2))
  until grep -q "$1" "$dir/log"; do
    [ $SECONDS -ge $deadline ] && fail "no '$1' within $2 s"
    kill -0 "$pid" 2>/dev/null || fail "sddt sketch exited before '$1'"
    sleep 0.2
  done
}

# A 640x480 camera at the origin looking along +z at the wall z = 2 (the pixels are ignored).
cat >"$dir/scene.json" <<'JSON'
{"camera": {"width": 640, "height": 480, "K": [[500, 0, 320], [0, 500, 240], [0, 0, 1]],
            "dist": [0, 0, 0, 0, 0],
            "T_world_camera": [[1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]]},
 "plane": {"point": [0, 0, 2], "normal": [0, 0, 1]},
 "pixels": [[320, 240]]}
JSON

"$sddt" sketch --scene "$dir/scene.json" -o "$dir/out" --max-time 8 >"$dir/log" 2>&1 &
pid=$!
wait_for "window open" 60
win=
for _ in $(seq 100); do
  win=$(xdotool search --onlyvisible --name "sddt sketch" 2>/dev/null | head -1)
  [ -n "$win" ] && break
  sleep 0.2
done
[ -n "$win" ] || fail "no window named 'sddt sketch'"
sleep 1  # let the first frames be shown

# Without a window manager the window sits where Qt put it; move in screen coordinates.
eval "$(xdotool getwindowgeometry --shell "$win")"
# An egg-shaped loop around the image centre drawn as a hand does, with button 1: 97 mouse
# positions with 1-2 px of jitter, ending 7 % past its start (an overshoot the repair trims).
moves=$(awk 'BEGIN { for (k = 0; k <= 96; ++k) { t = 2 * 3.14159265 * k / 90;
  jx = 1.6 * sin(7.3 * k); jy = 1.6 * cos(5.1 * k + 1);
  printf "mousemove %d %d sleep 0.02 ", X + 320 + 160 * cos(t) + jx, Y + 240 - 110 * sin(t) * (1 + 0.25 * cos(t)) + jy } }' X="$X" Y="$Y")
# shellcheck disable=SC2086  # $moves is a list of xdotool commands
xdotool mousemove $((X + 480)) $((Y + 240)) sleep 0.2 mousedown 1 sleep 0.1 $moves sleep 0.1 mouseup 1
wait_for "stroke of" 20
sleep 0.5
xdotool key Return
wait_for "repaired: trimmed an overshoot" 20
wait_for "fit started" 20
wait_for "fit done" 180
xdotool key s
wait_for "saved" 30
xdotool key Escape
for _ in $(seq 100); do
  kill -0 "$pid" 2>/dev/null || break
  sleep 0.2
done
kill -0 "$pid" 2>/dev/null && fail "the window did not close on Esc"
wait "$pid" || fail "sddt sketch exited with status $?"
pid=

for f in sketch.csv model.json overlay.png; do
  [ -s "$dir/out/$f" ] || fail "$f was not saved"
done
"$sddt" eval "$dir/out/model.json" "$dir/out/sketch.csv" >"$dir/eval.txt" 2>&1 ||
  { cat "$dir/eval.txt"; fail "sddt eval rejected the saved model and sketch"; }
cat "$dir/eval.txt"
echo "sketch_window_test: OK"
