#!/bin/sh
# The nested window judged as a distribution: round-off twins of a window of the impact flume
# from x_c = START (default 11 m) at δx FINE, driven by one whole-flume run at δx COARSE (its
# row of gauges every 80 mm over the 1.2 m past x_c, to 9.5 s), read by benchmarks/impact_ensemble.py and
# appended to benchmarks/results/impact_ensemble.jsonl beside the whole flume's own twins
# (jsph ensemble impact --twins N --dx FINE ...): at one δx the window's probes should be
# drawn from the whole flume's distribution. The windows start with the flume (window_t0 = 0,
# see benchmarks/window_impact.sh), from the line of the whole flume's lattice at FINE
# nearest START (its columns are 14.5 m / round(14.5 m / FINE) apart: 8.01104972 m for 8 m at
# FINE = 0.04, where 14.5 m is no whole number of δx).
#
# The same command again goes on where it stopped: the driving run is kept, and the twins
# resume (jsph ensemble --resume: finished members read back, an interrupted one continued
# from its last checkpoint, written every 0.5 s of simulated time).
#
# With READING=reaction in the environment the twins also record the end wall's reaction and
# their probes read it (`--set reaction=end`: /probes/NAME/p_reaction beside p), in a folder of
# their own (twins_..._reaction); benchmarks/impact_ensemble.py reads both.
#
#   [READING=reaction] sh benchmarks/window_ensemble.sh DIR FINE COARSE [TWINS [START]]     (run files go to DIR)
set -e
dir=${1:?give a folder for the run files}
fine=${2:?give the dx of the window (m)}
coarse=${3:?give the dx of the driving run (m)}
twins=${4:-4}
start=$(python -c "s = 14.5 / round(14.5 / $fine); print(f'{round(${5:-11.0} / s) * s:.9g}')")
mkdir -p "$dir"
row=$(python -c "print(','.join(f'{$start + 0.08 * k:.9g}' for k in range(16)))")
gauges="[2.8,$row,13.5]"
drive="$dir/full_${coarse}_row_${start}.h5"
[ -f "$drive" ] || jsph run impact --dx "$coarse" --t-end 9.5 --snapshot-every 9.5 --set cfl=1.0 --set "gauges=$gauges" \
  --out "$drive"
# the piston's stroke from the driving run (written beside the first window's file), then the twins with it
name="${fine}_from_${coarse}_at_${start}"
case "${READING:-}" in
  "") reading="" suffix="" ;;
  reaction) reading="--set reaction=end" suffix="_reaction" ;;
  *) echo "READING=$READING: allowed reaction (or unset)" >&2; exit 2 ;;
esac
first="$dir/window_$name.h5"
jsph run impact --dx "$fine" --t-end 0.01 --snapshot-every 0.01 --set cfl=1.0 --set "gauges=[13.5]" --set "window_start=$start" \
  --set window_t0=0 --coarse "$drive" --out "$first"
jsph ensemble impact --twins "$twins" --dx "$fine" --t-end 9.5 --snapshot-every 9.5 --set cfl=1.0 --set "gauges=[13.5]" \
  --set "window_start=$start" --set window_t0=0 --set "window_stroke=$dir/window_$name.stroke.csv" \
  --set checkpoint_every=0.5 $reading --out-dir "$dir/twins_$name$suffix" --resume
root=$(cd "$(dirname "$0")/.." && pwd)  # the record goes to the repository's results, from any folder
python "$root/benchmarks/impact_ensemble.py" "$dir/twins_$name$suffix" --driven-by "$coarse" \
  --record "$root/benchmarks/results/impact_ensemble.jsonl"
