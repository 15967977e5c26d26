#!/bin/bash
# The figures of docs/PERFORMANCE.md's "Snapshots at scale": phong's batch, thumbnails and
# single 1920x1080 snapshots of ../shared/gltf/real against f3d (Debian's f3d package),
# the programs taking turns, under one Xvfb. Needs a release build, f3d, Xvfb, bc and
# GNU time (apt-get install f3d xvfb bc time).
#
# usage: tools/snapshots_vs_f3d.sh [REAL_FOLDER]
set -u
cd "$(dirname "$0")/.."
P=${PHONG:-target/release/phong}
REAL=${1:-../shared/gltf/real}
M=$(mktemp -d)
trap 'rm -rf "$M"; kill $XP 2>/dev/null' EXIT
mapfile -t FILES < <(find "$REAL" -type f \( -iname '*.gltf' -o -iname '*.glb' \) | sort)
Xvfb :78 -screen 0 2048x2048x24 >/dev/null 2>&1 & XP=$!
sleep 2
seconds() { local s; s=$(date +%s.%N); "$@" >/dev/null 2>&1; local rc=$?; echo "$(echo "$(date +%s.%N) - $s" | bc) $rc"; }
echo "${#FILES[@]} files"
for run in 1 2; do
    rm -rf "$M/batch"
    /usr/bin/time -f "phong batch at 512x512: %e s wall, %M KB peak RSS" \
        "$P" snapshot "$REAL" --out-dir "$M/batch" --width 512 --height 512 2>&1 >/dev/null | tail -1
    total=0; failed=0
    for f in "${FILES[@]}"; do
        read -r d rc < <(seconds env DISPLAY=:78 f3d --dry-run --output "$M/f.png" --resolution 512,512 "$f")
        total=$(echo "$total + $d" | bc); [ "$rc" = 0 ] || failed=$((failed + 1))
    done
    echo "f3d once per file at 512x512: $total s, $failed failed"
done
largest=0; which=
for f in "${FILES[@]}"; do
    kb=$(/usr/bin/time -f "%M" "$P" snapshot "$f" -o "$M/s.png" --force --width 512 --height 512 2>&1 >/dev/null | tail -1)
    if [ "$kb" -gt "$largest" ] 2>/dev/null; then largest=$kb; which=$f; fi
done
echo "largest single file: $largest KB peak RSS ($which)"
for run in 1 2; do
    pt=0; ft=0; pf=0; ff=0
    for f in "${FILES[@]}"; do
        read -r d rc < <(seconds "$P" thumbnail "$f" "$M/p.png" --size 256)
        pt=$(echo "$pt + $d" | bc); [ "$rc" = 0 ] || pf=$((pf + 1))
        read -r d rc < <(seconds env DISPLAY=:78 f3d --dry-run -sta --no-background --output="$M/t.png" --resolution=256,256 "$f")
        ft=$(echo "$ft + $d" | bc); [ "$rc" = 0 ] || ff=$((ff + 1))
    done
    echo "thumbnails at 256: phong $pt s ($pf failed), f3d $ft s ($ff failed)"
done
echo "--aa auto here: $("$P" snapshot "${FILES[0]}" -o "$M/probe.png" --width 16 --height 16)"
for name in FlightHelmet 2CylinderEngine; do
    f=$(find "$REAL/$name" -maxdepth 1 -name '*.gl[tb]*' | head -1)
    for run in 1 2 3; do
        read -r a _ < <(seconds "$P" snapshot "$f" -o "$M/a.png" --force --width 1920 --height 1080)
        read -r b _ < <(seconds env DISPLAY=:78 f3d --dry-run --fxaa --output="$M/b.png" --resolution=1920,1080 "$f")
        read -r c _ < <(seconds "$P" snapshot "$f" -o "$M/c.png" --force --width 1920 --height 1080 --aa none)
        read -r d _ < <(seconds env DISPLAY=:78 f3d --dry-run --output="$M/d.png" --resolution=1920,1080 "$f")
        read -r e _ < <(seconds "$P" snapshot "$f" -o "$M/e.png" --force --width 1920 --height 1080 --aa msaa)
        echo "$name 1920x1080: default (--aa auto) $a s against f3d --fxaa $b s ($(echo "scale=2; $a / $b" | bc)); --aa msaa $e s ($(echo "scale=2; $e / $b" | bc)); --aa none $c s against f3d $d s ($(echo "scale=2; $c / $d" | bc))"
    done
done
