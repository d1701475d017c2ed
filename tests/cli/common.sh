# Shared by the command-line tests: $DECM is the executable, $PRESETS the presets dir.
set -u
DECM=${DECM:?set DECM to the decm executable}
WORK=$(mktemp -d)
trap 'rm -rf "$WORK"' EXIT
fail() { echo "FAIL: $*"; exit 1; }
# a small, quick wedge: 4 layers of 60 discs, a fast backstop
SMALL=(--set pack.rows=4 --set pack.bottom_row=60 --set backstop.step_m=0.05 --set output.metrics_every_m=20 --set output.stage_every_m=40)
json_field() { sed -n "s/.*\"$2\": \"\{0,1\}\([^\",]*\)\"\{0,1\},\{0,1\}$/\1/p" "$1" | head -n 1; }
