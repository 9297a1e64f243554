#!/bin/sh
# The nested window's acceptance on the impact flume (benchmarks/window_coupling.py, records
# appended to benchmarks/results/window_coupling.jsonl): whole-flume runs at 40 and 80 mm
# (20 mm too with --with-20mm, ~25 min on 2 cores) with gauges every 80 mm over the 1.2 m
# past the window's start x_c = 11 m; windows from x_c at 40 mm driven by the 40 mm run (one
# δx: the coupling alone) and by the 80 mm run (2x coarser), and at 20 mm driven by the 40 and
# 80 mm runs (2x and 4x coarser), each compared near the wall with the whole flume at the
# window's δx. The windows start with the flume (window_t0 = 0): the still water on the
# beach settles in the first seconds (at 11 m, 20 mm: η down 5-10 mm, a current of 1-2
# cm/s), so a window started later from rest would not start from the coarse run's state.
# A window's start lies on its δx's whole-flume lattice: 11 m at 20 mm, 11.0151934 m
# (275 × 14.5 / 362) at 40 mm, where 14.5 m is no whole number of δx; the row holds both.
#
#   sh benchmarks/window_impact.sh DIR [--with-20mm]      (run files go to DIR)
set -e
dir=${1:?give a folder for the run files}
mkdir -p "$dir"
gauges="[2.8,11.0,11.0151934,11.08,11.16,11.24,11.32,11.4,11.48,11.56,11.64,11.72,11.8,11.88,11.96,12.04,12.12,12.2,13.5]"
full="0.04 0.08"
[ "$2" = "--with-20mm" ] && full="0.02 $full"
for dx in $full; do
  jsph run impact --dx $dx --t-end 11.5 --snapshot-every 0.5 --set cfl=1.0 --set "gauges=$gauges" --out "$dir/full_$dx.h5"
done
window() {  # window δx, coarse δx
  out="$dir/window_$1_from_$2.h5"
  x_c=11.0
  [ "$1" = "0.04" ] && x_c=11.0151934
  jsph run impact --dx $1 --set cfl=1.0 --snapshot-every 0.5 --set "gauges=[13.5]" --set window_start=$x_c \
    --set window_t0=0 --coarse "$dir/full_$2.h5" --out "$out"
  [ -f "$dir/full_$1.h5" ] && python benchmarks/window_coupling.py --full "$dir/full_$1.h5" --window "$out" \
    --record benchmarks/results/window_coupling.jsonl
  return 0
}
window 0.04 0.04
window 0.04 0.08
window 0.02 0.04
window 0.02 0.08
# the spread the comparison has to beat: the whole flume at 40 mm against its round-off twin
jsph run impact --dx 0.04 --t-end 11.5 --snapshot-every 0.5 --set cfl=1.0 --set "gauges=$gauges" --set rho0=1000.001 \
  --out "$dir/full_0.04_twin.h5"
python benchmarks/window_coupling.py --full "$dir/full_0.04.h5" --window "$dir/full_0.04_twin.h5" \
  --record benchmarks/results/window_coupling.jsonl
