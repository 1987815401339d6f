#!/usr/bin/env bash
# Benchmark of the forest stage against scikit-learn on the same data, split,
# folds and grid (docs/forest.md, "Benchmark").
#
#  1. a synthetic campaign of realistic size (BENCH_ROWS, default 6000 rows,
#     dustrim-synth-outcomes: gain below a KE threshold, loss growing with
#     log KE, compaction with KE), or a real one (BENCH_OUTCOMES=FILE);
#  2. dustrim-forest on it with the bench grid, exporting the data set, the
#     split, the folds and the balanced rows as CSV; hyperfine times the
#     whole program (BENCH_RUNS runs);
#  3. tests/bench/forest_sklearn.py runs the same protocol in scikit-learn
#     (Debian's python3-sklearn, /usr/bin/python3) and prints both sets of
#     metrics, whether they agree within sklearn's cross-validation spread,
#     and sklearn's wall time for the grid searches and refits.
# Both sides use BENCH_THREADS threads (OpenMP trees / forest n_jobs).
set -eu
B=build/bin
ROWS=${BENCH_ROWS:-6000}
THREADS=${BENCH_THREADS:-2}
RUNS=${BENCH_RUNS:-2}
# The bench grid: the default run's grid without the max_features axis
# (half the fits, so that the sklearn side stays within a few minutes).
GRID=(--set grid.n_trees=${BENCH_TREES:-100} --set grid.max_depth=0,12 --set grid.min_leaf=1,4
      --set grid.max_features=${BENCH_MTRY:-0} --set grid.folds=5)
W=build/bench/forest
mkdir -p "$W"
PY=/usr/bin/python3
if ! $PY -c 'import sklearn' 2>/dev/null; then
  echo "bench_forest: $PY has no sklearn (apt-get install python3-sklearn); skipped"
  exit 0
fi

# BENCH_OUTCOMES=data/default/outcomes.h5 compares on a real campaign instead
if [ -n "${BENCH_OUTCOMES:-}" ]; then
  cp "$BENCH_OUTCOMES" "$W/outcomes.h5"
  ROWS="$(h5dump -d /collisions/index -H "$W/outcomes.h5" | grep -o '( [0-9]* )' | head -1 | tr -d '() ') real"
else
  $B/dustrim-synth-outcomes --set rows="$ROWS" -o "$W/outcomes.h5"
fi
CMD="OMP_NUM_THREADS=$THREADS $B/dustrim-forest --config pipeline/config/default/forest.conf \
 ${GRID[*]} --outcomes $W/outcomes.h5 -o $W/forest.h5 --metrics $W/metrics.dat \
 --macros $W/macros.tex --export $W/data.csv"
echo "== dustrim-forest ($ROWS rows${BENCH_OUTCOMES:+ from $BENCH_OUTCOMES}, $THREADS threads)"
eval "$CMD"
if command -v hyperfine > /dev/null; then
  hyperfine --runs "$RUNS" --export-json "$W/hyperfine.json" "$CMD > /dev/null" | grep -E "Time|Range"
fi
echo "== scikit-learn $($PY -c 'import sklearn; print(sklearn.__version__)') (same data, split, folds, grid)"
$PY tests/bench/forest_sklearn.py "$W/data.csv" --ours "$W/metrics.dat" --jobs "$THREADS" --seeds "${BENCH_SEEDS:-3}"
