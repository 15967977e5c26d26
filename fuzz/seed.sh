#!/usr/bin/env bash
# Seeds fuzz/corpus/<target>/ (ignored by git) from the shared glTF corpus (real and
# invalid files), the repository's assets and the regression inputs. Run from the
# repository root: fuzz/seed.sh [SHARED_DIR]
set -euo pipefail
shared="${1:-../shared}"
corpus=fuzz/corpus
mkdir -p "$corpus"/{gltf_json,glb,eval_json,scene_json,light_edits,texture}
copy() { # copy FILE TARGET: under a name made from its path, so nothing collides
    local name
    name=$(echo "${1#../}" | tr '/ ' '__')
    cp -f "$1" "$corpus/$2/$name"
}
if [ -d "$shared/gltf" ]; then
    while IFS= read -r -d '' f; do copy "$f" gltf_json; done < <(find "$shared/gltf" -name '*.gltf' -size -2M -print0)
    while IFS= read -r -d '' f; do copy "$f" glb; done < <(find "$shared/gltf" -name '*.glb' -size -2M -print0)
    while IFS= read -r -d '' f; do copy "$f" texture; done < <(find "$shared/gltf" \( -name '*.png' -o -name '*.jpg' -o -name '*.jpeg' \) -size -64k -print0)
else
    echo "warning: $shared/gltf not found: seeding from the repository only" >&2
fi
while IFS= read -r -d '' f; do copy "$f" gltf_json; done < <(find assets -name '*.gltf' -print0)
while IFS= read -r -d '' f; do copy "$f" eval_json; done < <(find assets/examples -name '*.json' -print0)
while IFS= read -r -d '' f; do copy "$f" texture; done < <(find assets -name '*.png' -size -512k -print0)
# Texture seeds are kept small (under 64 KiB): decoding megapixel images makes the
# texture target run at a few executions a second.
# Scene JSON and light edits: made by phong itself from the bundled scene ($PHONG: a
# phong binary already built, e.g. target/debug/phong; else cargo builds one).
if [ -n "${PHONG:-}" ]; then
    "$PHONG" convert assets/scenes/default.gltf "$corpus/scene_json/default.json" --force >/dev/null
else
    cargo run --release -q --bin phong -- convert assets/scenes/default.gltf "$corpus/scene_json/default.json" --force >/dev/null
fi
while IFS= read -r -d '' f; do copy "$f" light_edits; done < <(find assets -name '*edits*.json' -print0)
# Every saved regression input seeds its target too.
for dir in fuzz/regressions/*/; do
    [ -d "$dir" ] || continue
    target=$(basename "$dir")
    cp -f "$dir"* "$corpus/$target/" 2>/dev/null || true
done
for t in "$corpus"/*; do echo "$(basename "$t"): $(ls "$t" | wc -l) seeds"; done
