#!/usr/bin/env bash
# Remakes every picture in docs/images from the classroom presets, headless:
#   bash docs/images/make.sh            (runs what is missing under runs/, then draws)
# DECM: the decm executable (default build/app/decm); RUNS: where the runs go (runs).
# Drawing takes seconds once the runs exist; `decm info PRESET` estimates each run's time.
set -euo pipefail
cd "$(dirname "$0")/../.."
DECM=${DECM:-build/app/decm}
RUNS=${RUNS:-runs}
OUT=docs/images
TMP=$(mktemp -d)
trap 'rm -rf "$TMP"' EXIT

run() {  # run NAME PRESET [--set ...]: unless RUNS/NAME finished already
  local name=$1 preset=$2
  shift 2
  if ! grep -q '"status": "done"' "$RUNS/$name/summary.json" 2>/dev/null; then
    "$DECM" run "$preset" --out "$RUNS/$name" --quiet "$@"
  fi
}
run classroom-weak-base classroom-weak-base
run classroom-mub0.5 classroom-weak-base --set base.mu=0.5 --set left.mu=0.5 --set backstop.mu=0.5
run classroom-strong-base classroom-strong-base
run fig3-shear-box fig3-shear-box
run fig17-short fig17-stepped --set backstop.shortening=0.15

W=$RUNS/classroom-weak-base M=$RUNS/classroom-mub0.5 S=$RUNS/classroom-strong-base
for mode in height shift uplift velocity force; do
  "$DECM" render "$W" --mode "$mode" --stages -1 --wedge --size 800x0 --out "$TMP/$mode" > /dev/null 2>&1
  cp "$TMP/$mode"/*.png "$TMP/mode-$mode.png"
done
"$DECM" render "$W" --mode shift --colormap viridis --stages -1 --wedge --size 800x0 --out "$TMP/v" > /dev/null 2>&1
cp "$TMP/v"/*.png "$TMP/mode-shift-viridis.png"
"$DECM" figure fig3 "$RUNS/fig3-shear-box" --size 800x500 --out "$TMP/fig3.png"
"$DECM" figure fig4 "$W" "$M" "$S" --width 1000 --out "$TMP/fig4.png"
"$DECM" figure fig5 "$W" --at 3,4.5,6,7.5,9 --width 1000 --out "$TMP/fig5.png"
"$DECM" figure fig8 "$W" "$M" "$S" --size 800x500 --out "$TMP/fig8.png"
"$DECM" figure fig11 "$W" "$M" "$S" --size 800x500 --out "$TMP/fig11.png"
"$DECM" figure fig15 "$S" --at 3,6,9 --width 1000 --out "$TMP/fig15.png"
"$DECM" figure fig17 "$RUNS/fig17-short" --at 2.7,6.8 --width 1000 --out "$TMP/fig17.png"

# 256-colour palettes keep the repository small (the pictures are flat greys)
for f in "$TMP"/mode-*.png "$TMP"/fig*.png; do
  ffmpeg -loglevel error -y -i "$f" \
    -vf "split[a][b];[a]palettegen=max_colors=256:reserve_transparent=0[p];[b][p]paletteuse=dither=none" \
    "$OUT/$(basename "$f")"
done
echo "docs/images: $(ls "$OUT"/*.png | wc -l) pictures"
