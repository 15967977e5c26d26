#!/bin/sh
# Snapshots of a model library, one `phong snapshot` per top-level folder, run by GNU
# parallel: on this machine's cores, or over many machines with the options GNU parallel
# reads from $PARALLEL (for example PARALLEL="--sshloginfile hosts --return {/}" or a
# shared file system). The PNGs are named as one run of
# `phong snapshot LIBRARY --out-dir OUT` names them (OUT/LIBRARY-NAME/FOLDER/...), so
# the shards' outputs merge by copying them into one folder.
#
# usage: shard-with-parallel.sh LIBRARY OUT [snapshot options, e.g. --width 512]
# PHONG names the binary (default: phong). Exits non-zero when any file failed.
set -eu
library=${1:?usage: shard-with-parallel.sh LIBRARY OUT [snapshot options]}
out=${2:?usage: shard-with-parallel.sh LIBRARY OUT [snapshot options]}
shift 2
phong=${PHONG:-phong}
name=$(basename "$(realpath "$library")")
status=0
# The top-level folders that hold scene files (one shard each), in name order.
find "$library" -mindepth 2 -type f \( -iname '*.gltf' -o -iname '*.glb' \) |
    sed "s|^$library/*\([^/]*\)/.*|$library/\1|" | sort -u |
    parallel --will-cite --halt never "$phong" snapshot {} --out-dir "$out/$name" "$@" || status=$?
# Scene files at the library's top level: one more shard.
top=$(find "$library" -mindepth 1 -maxdepth 1 -type f \( -iname '*.gltf' -o -iname '*.glb' \) | sort)
if [ -n "$top" ]; then
    # shellcheck disable=SC2086 # one word per file
    "$phong" snapshot $top --out-dir "$out/$name" "$@" || status=$?
fi
exit "$status"
