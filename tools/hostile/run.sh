#!/bin/bash
# usage: tools/hostile/run.sh FOLDER (P=path/to/phong; default target/release/phong)
# Runs each case through the commands; prints one line per (case, command) with rc,
# peak RSS, time and the first stderr line; flags panics, rc outside 0/1/2, over 1 GiB or 60 s.
P=${P:-$(dirname "$0")/../../target/release/phong}
D=$1
W=$(mktemp -d)
for f in "$D"/*.gltf "$D"/*.json; do
  [ -f "$f" ] || continue
  n=$(basename "$f")
  for cmd in inspect snapshot convert-obj convert-glb convert-json; do
    rm -rf "$W"/*
    case $cmd in
      inspect) args=(inspect "$f");;
      snapshot) args=(snapshot "$f" -o "$W/s.png" --width 96 --height 64);;
      convert-obj) args=(convert "$f" "$W/o.obj");;
      convert-glb) args=(convert "$f" "$W/o.glb");;
      convert-json) args=(convert "$f" "$W/o.json");;
    esac
    start=$(date +%s%N)
    /usr/bin/time -f "%M" -o "$W/rss" timeout 90 "$P" "${args[@]}" > "$W/out" 2> "$W/err"
    rc=$?
    ms=$(( ($(date +%s%N) - start) / 1000000 ))
    rss=$(tail -1 "$W/rss")
    first=$(grep -v "^warning\|^note\|^exposure" "$W/err" | head -1 | cut -c1-150)
    warns=$(grep -c "^warning" "$W/err")
    flag=""
    grep -q "panicked" "$W/err" && flag="$flag PANIC"
    case $rc in 0|1|2) ;; *) flag="$flag RC=$rc";; esac
    [ "${rss:-0}" -gt 1048576 ] && flag="$flag RSS"
    [ $ms -gt 60000 ] && flag="$flag SLOW"
    # Outputs hold no NaN or inf (OBJ) and read back (glTF, GLB, scene JSON: a
    # non-finite number is written as null there, which phong refuses on reading).
    if [ $rc = 0 ]; then
      for o in "$W"/o.obj "$W"/o.mtl; do
        [ -f "$o" ] && grep -a -q -i -w "nan\|inf" "$o" && flag="$flag NONFINITE"
      done
      for o in "$W"/o.glb "$W"/o.json; do
        [ -f "$o" ] || continue
        "$P" inspect "$o" >/dev/null 2>"$W/rb" || flag="$flag READBACK:$(head -1 "$W/rb" | cut -c1-80)"
      done
    fi
    printf "%-36s %-13s rc=%s %6d KB %6d ms w=%s%s | %s\n" "$n" "$cmd" "$rc" "${rss:-0}" "$ms" "$warns" "$flag" "$first"
  done
done
rm -rf "$W"
