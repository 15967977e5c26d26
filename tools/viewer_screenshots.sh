#!/bin/sh
# Regenerates docs/viewer/*.png: the viewer on the bundled scene under Xvfb, driven by
# xdotool (Debian: xvfb xdotool imagemagick python3-pil). The clicks assume the default
# layout at 1280x720 (lights panel open, nothing else selected).
#   sh tools/viewer_screenshots.sh [target/release/phong]
set -eu
PHONG=${1:-target/release/phong}
OUT=docs/viewer
mkdir -p "$OUT"
export DISPLAY=:97
Xvfb "$DISPLAY" -screen 0 1280x720x24 >/dev/null 2>&1 &
XVFB=$!
STATE=$(mktemp -d)
trap 'kill $VIEWER $XVFB 2>/dev/null || true; rm -rf "$STATE"' EXIT
sleep 1
# A state and config folder of its own: no recent files, no saved layout.
XDG_STATE_HOME=$STATE XDG_CONFIG_HOME=$STATE "$PHONG" view assets/scenes/default.gltf >/dev/null 2>&1 &
VIEWER=$!
sleep 6
xdotool search --sync --name phong windowfocus
shot() { sleep 1.5; import -window root "$STATE/$1.png"; python3 -c "
from PIL import Image; Image.open('$STATE/$1.png').convert('RGB').resize((960, 540), Image.LANCZOS).save('$OUT/$1.png', optimize=True)"; }
# The spot light's editor and plots.
xdotool mousemove 100 129 click 1; xdotool mousemove 200 560; shot light-plots
# Grid, axes and the lights' gizmos (View > grid and axes).
xdotool mousemove 90 12 click 1; sleep 0.7; xdotool mousemove 130 85 click 1; xdotool key Escape
xdotool mousemove 1000 600; shot grid-gizmos
# F1: every shortcut.
xdotool key F1; shot help; xdotool key F1
# File > Open with a typed path, then its error.
xdotool key ctrl+o; sleep 0.7; xdotool type --delay 20 "scenes/missing.gltf"; shot open-dialog
xdotool key Return; shot error-notice
xdotool key Escape
# The materials: close Lights, Light model and Shadow plane, open Materials and its first.
xdotool mousemove 43 37 click 1; sleep 0.5; xdotool mousemove 60 60 click 1; sleep 0.5
xdotool mousemove 60 83 click 1; sleep 0.5; xdotool mousemove 52 106 click 1; sleep 0.5
xdotool mousemove 60 129 click 1; xdotool mousemove 1000 600; shot materials
# The timeline: the bundled animated scene (a fresh layout), played for 2.5 s with
# Space, then paused.
kill $VIEWER; sleep 1; rm -rf "$STATE"; mkdir -p "$STATE"
XDG_STATE_HOME=$STATE XDG_CONFIG_HOME=$STATE "$PHONG" view assets/scenes/animated.gltf >/dev/null 2>&1 &
VIEWER=$!
sleep 6
xdotool search --sync --name phong windowfocus
xdotool mousemove 1000 600; xdotool key space; sleep 2.5; xdotool key space; shot timeline
# The circling spot selected: its playing (animated) values and the note on editing them.
xdotool mousemove 155 106 click 1; xdotool mousemove 1000 600; shot animated-light
