#!/usr/bin/env bash
# Makes the fuzz targets' seed inputs in OUT/{preset,set,snapshot,stages} from the repo's
# presets and one tiny run of `decm`, so that no binary run file is committed and the
# seeds always have the format of the program being fuzzed.
#   bash tests/fuzz/make_seeds.sh DECM OUT
# DECM: the decm executable (a normal build's build/app/decm).
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
repo="$(cd "$here/../.." && pwd)"
decm="$1"
out="$2"
rm -rf "$out"
mkdir -p "$out"/{preset,set,snapshot,stages}

# preset: each preset as it is (its `extends` then names a file the target's directory
# lacks), and with the file it extends as base.toml after a NUL (fuzz_preset.cpp), that
# file's own `extends` dropped.
for p in "$repo"/presets/*.toml; do
  name="$(basename "$p" .toml)"
  cp "$p" "$out/preset/$name"
  base="$(sed -n 's/^extends *= *"\(.*\)".*/\1/p' "$p")"
  if [ -n "$base" ] && [ -f "$repo/presets/$base" ]; then
    {
      sed 's/^extends *=.*/extends = "base.toml"/' "$p"
      printf '\0'
      grep -v '^extends' "$repo/presets/$base"
    } > "$out/preset/$name+base"
  fi
done

# the TOML targets' dictionary: TOML's pieces (toml.dict) and the schema's keys, read from
# its table in engine/preset_schema.cpp, with their leaves and sections
{
  cat "$here/toml.dict"
  grep -oE '^ *\{"[a-zA-Z_.0-9]+",' "$repo/engine/preset_schema.cpp" | grep -oE '[a-zA-Z_.0-9]+' | while read -r k; do
    echo "key_${k//./_}=\"$k\""
    if [ "${k#*.}" != "$k" ]; then
      echo "leaf_${k//./_}=\"${k#*.}\""
      echo "section_${k%%.*}=\"[${k%%.*}]\""
    fi
  done | sort -u
} > "$out/toml.dict"

# the run whose config the snapshot target loads against (fuzz_snapshot.cpp): 19 discs,
# settled, then 200 steps of compression
run="$out/run"
"$decm" run classroom-weak-base --set pack.rows=2 --set pack.bottom_row=10 --steps 200 --out "$run" --quiet

# set: every key of the run's complete config.toml as one --set line each, in one input,
# and each section's keys as an input of their own
awk '/^\[/ { s = substr($0, 2, length($0) - 2); next }
     /=/ { k = $1; sub(/^[^=]*= */, ""); print (s == "" ? k : s "." k) "=" $0 }' "$run/config.toml" > "$out/set/all"
sed -n 's/^\[\(.*\)\]$/\1/p' "$run/config.toml" | while read -r s; do
  grep "^$s\." "$out/set/all" > "$out/set/$s" || true
done

# snapshot: the control byte (fuzz_snapshot.cpp), then the file; with the checksum fixed
# up and as it is
{ printf '\1'; cat "$run/snapshot.bin"; } > "$out/snapshot/fixed"
{ printf '\0'; cat "$run/snapshot.bin"; } > "$out/snapshot/raw"

# stages: the run's file (a header and its records)
cp "$run/stages.bin" "$out/stages/run"
rm -rf "$run"
echo "seeds in $out: $(find "$out" -type f | wc -l) files, $(du -sk "$out" | cut -f1) kB"
