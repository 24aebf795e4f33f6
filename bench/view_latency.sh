#!/bin/sh
# surf4 view's interaction latency: the viewer under Xvfb (Mesa llvmpipe for the window), panel
# shown, a 1024x1024 window, dragged with xdotool (left-drag, one motion event every INTERVAL
# seconds, EVENTS of them), then `q`. Prints `--stats`' JSON: ms_latency_median/max (GLFW's
# delivery of each motion event to the first frame on screen that shows it, after the swap
# with GL finished), ms_latency_bound_median/max (the same from the earliest the event can
# have reached the window unseen), latency_events, ms_frame_median.
# With PAUSE > 0 the drag stops for PAUSE seconds after every 30 events (stop and go: the
# full-quality frame starts drawing in each stop, and the next motion meets it).
# Usage: bench/view_latency.sh [surf4] [preset] [backend] [upload] [events] [interval] [pause]
set -eu
SURF4=${1:-build/release/app/surf4}
PRESET=${2:-a}
BACKEND=${3:-raster}
UPLOAD=${4:-persistent}
EVENTS=${5:-120}
INTERVAL=${6:-0.01}
PAUSE=${7:-0}
case $SURF4 in /*) ;; *) SURF4=$(pwd)/$SURF4 ;; esac
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
# A back-and-forth drag right of the panel: 40 pixels a step, turning the view every event.
moves=""
i=0
while [ "$i" -lt "$EVENTS" ]; do
  x=$((560 + (i % 10) * 40)); [ $(((i / 10) % 2)) -eq 1 ] && x=$((920 - (i % 10) * 40))
  moves="$moves mousemove --window \$W $x 500 sleep $INTERVAL"
  [ "$PAUSE" != 0 ] && [ $((i % 30)) -eq 29 ] && moves="$moves sleep $PAUSE"
  i=$((i + 1))
done
cat >"$dir/drag.sh" <<DRAG
cd "$dir"
"$SURF4" view --preset "$PRESET" --size 1024x1024 --backend "$BACKEND" --upload "$UPLOAD" --stats >out.txt 2>err.txt &
pid=\$!
for i in \$(seq 1 1200); do grep -q 'surf4 view: ready' err.txt 2>/dev/null && break; kill -0 \$pid 2>/dev/null || break; sleep 0.05; done
W=\$(xdotool search --onlyvisible --name 'surf4 ' | head -n 1)
sleep 1
xdotool mousemove --window \$W 560 500 mousedown 1 sleep 0.05 $moves mouseup 1 sleep 1 key q
wait \$pid
DRAG
xvfb-run -a -s "-screen 0 1280x1024x24" sh "$dir/drag.sh"
cat "$dir/out.txt"
