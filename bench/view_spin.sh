#!/bin/sh
# surf4 view's frame rate: the viewer spinning under Xvfb (Mesa llvmpipe for the window), with
# the panel shown, for preset a (1.72 M points) and preset c (3.37 M points) at 1024x1024;
# each run prints `--stats`' JSON (frames, ms_frame_median: render + upload + panel + swap,
# ms_render_median, ms_upload_median, upload). Usage: bench/view_spin.sh [surf4] [frames] [backend] [upload]
# (upload: persistent or pbo, how the splatter's frames reach the window's texture)
set -eu
SURF4=${1:-build/release/app/surf4}
FRAMES=${2:-300}
BACKEND=${3:-raster}
UPLOAD=${4:-persistent}
for preset in a c; do
  printf '%s ' "$preset"
  xvfb-run -a -s "-screen 0 1280x1024x24" "$SURF4" view --preset "$preset" --size 1024x1024 \
    --backend "$BACKEND" --upload "$UPLOAD" --spin --stats --frames "$FRAMES" 2>/dev/null
done
