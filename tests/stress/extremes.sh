# Shared by the stress suite (tests/stress/stress_*.sh) and its light version
# in make check (tests/test_tradeoff_cli.sh): run chosen collisions with
# dustrim-tradeoff at the default timestep factor and at half of it, then
# assert, per collision, the four properties of issue 7's extremes.
#
#   extreme_run DIR NAME PILES PROJ SPEED COLLIDE_CONF "select lines" [--set ...]
#       one speed (campaign speed_min = speed_max = SPEED); the reference is
#       $EXTREME_REF, by default model.dt_factor=0.01 model.eta_factor=0.05
#       (half the default timestep, the same tangential regularisation
#       eta = eta_factor m_red / dt), the one setting "default" is
#       collide.conf itself (with its model.dt_retries: a run stopped by a
#       safety check is rerun at half the timestep); writes DIR/NAME.runs
#       (the --runs table).
#   extreme_check DIR/NAME.runs EMAX EWELL VFAC VFLOOR TOL
#       prints ok / not ok lines:
#       - every run has status 0 (no NaN, no overlap or timestep stop, after
#         the engine's own timestep retries, which are reported), or, with
#         EXTREME_REFUSE=STATUS, every run of the scene stops with exactly
#         that status: a documented refusal (docs/engine.md), and then the
#         three checks below are skipped (there is no outcome to check);
#       - the energy budget closes: the largest |budget residual| (the
#         engine's energy_error x impact KE) <= EMAX x max(KE, N_pile EWELL);
#       - the fastest grain is slower than VFAC x max(impact speed, VFLOOR);
#       - default and half-timestep outcomes agree: |d displaced fraction|,
#         |d lost fraction| and |d (dthickness / thickness0)| <= TOL.
#
# The speed bound (docs/tradeoff.md, "Extremes"): a free grain struck by a
# body much heavier than itself rebounds elastically at up to twice the
# striking speed; one more such reflection inside the pile before the
# dissipative contacts share the momentum gives up to 4x, which VFAC = 4
# allows.  At the lowest speeds the grains are set moving by the adhesion
# well, not the impact: v_well = sqrt(2 f_adh delta_eq / m_red) of two of
# the smallest (0.5 um) ice grains is about 2 m/s (physics.md, "Timestep"),
# so VFLOOR = 5 m/s stands for it.
#
# The energy scale: at 0.01 m/s the impact KE (1e-19 J for a 1 um monomer)
# is far below the adhesion energy held in the pile's own contacts, which
# the integrator moves around while the pile rattles in its wells: about one
# well per grain, f_adh delta_eq = 4 pi R gamma delta_eq = 5e-16 J for two
# 0.5 um ice grains (the smallest pair; larger pairs hold more, as R^(5/3)).
# So the residual is judged against max(KE, N_pile x EWELL), EWELL = 5e-16 J.
# (Measured: at 0.01 m/s the residual is the same, 2.4e-16 J at dt_factor
# 0.02 and 6.1e-17 J at 0.01, for monomers of 0.5, 2.2 and 10 um on a
# 352-grain pile: the pile's, shrinking as dt^2.)
# stress_begin NAME: what every tests/stress script starts with: a scratch
# folder $T (removed on exit), the TAP counters n/fail with ok, bad and
# check, and the default run's libraries ($LIB, built if missing) and
# collide.conf ($C).
stress_begin() {
  T=$(mktemp -d "/tmp/dustrim-stress-$1.XXXXXX")
  trap 'rm -rf "$T"' EXIT
  n=0 fail=0
  ok() { n=$((n + 1)); echo "ok $n - $1"; }
  bad() { n=$((n + 1)); fail=1; echo "not ok $n - $1"; }
  check() { if eval "$2"; then ok "$1"; else bad "$1"; fi; }
  LIB=data/default
  [ -f $LIB/piles.h5 ] && [ -f $LIB/projectiles.h5 ] || make RUN=default $LIB/piles.h5 $LIB/projectiles.h5 >&2
  C=pipeline/config/default/collide.conf
}

extreme_run() {
  local dir=$1 name=$2 piles=$3 proj=$4 speed=$5 collide=$6 select=$7
  shift 7
  cat > "$dir/$name.campaign.conf" <<CONF
[campaign]
speed_min = $speed
speed_max = $speed
monomer_fraction = 0.5
CONF
  printf '[select]\n%s\nspeeds = 1\n[reference]\nsets = %s\n[stats]\nke_edges = 1e-30 1\n' \
    "$select" "${EXTREME_REF:-model.dt_factor=0.01 model.eta_factor=0.05}" > "$dir/$name.tradeoff.conf"
  build/bin/dustrim-tradeoff --config "$dir/$name.tradeoff.conf" --collide "$collide" \
    --campaign "$dir/$name.campaign.conf" --piles "$piles" --projectiles "$proj" \
    -o "$dir/$name.h5" --runs "$dir/$name.runs" "$@" > "$dir/$name.log" 2>&1
}

extreme_check() {
  local runs=$1 emax=$2 ewell=$3 vfac=$4 vfloor=$5 tol=$6 tag rc
  tag=$(basename "$runs" .runs)
  if [ ! -s "$runs" ]; then bad "$tag: the runs table exists"; return; fi
  # Columns: setting name case pile projectile aggregate speed ke status energy_error vmax
  #          cpu_s particle_steps displaced lost dthickness dporosity dmass pile_count retries
  local s
  s=$(awk '!/^#/ && $20 > 0 {printf "%s%s case %s: %d", n++ ? ", " : "", $2, $3, $20}' "$runs")
  echo "# $tag: runs rerun at a smaller timestep after a safety stop (model.dt_retries): ${s:-none}"
  if [ -n "${EXTREME_REFUSE:-}" ]; then
    s=$(awk -v want="$EXTREME_REFUSE" '!/^#/ {n++; if ($9 == want) k++} END {printf "%d of %d", k, n}' "$runs")
    check "$tag: refused as documented: every run stops with status $EXTREME_REFUSE ($s)" \
      '[ "${s% of *}" = "${s#* of }" ] && [ "${s#* of }" != 0 ]'
    return
  fi
  s=$(awk '!/^#/ && $9 != 0 {n++} END {print n + 0}' "$runs")
  check "$tag: every run has status 0 (no NaN or safety stop) [$s failed]" '[ "$s" = 0 ]'
  s=$(awk -v ew="$ewell" '!/^#/ {fl = $19 * ew; r = $10 * $8 / ($8 > fl ? $8 : fl);
        if (!(r == r)) r = 1e9; if (r > w) w = r} END {printf "%.3g", w}' "$runs")
  check "$tag: energy budget closed: residual / max(KE, N_pile x $ewell J) = $s <= $emax" \
    'awk -v a="$s" -v b="$emax" "BEGIN {exit !(a + 0 <= b + 0)}"'
  # A failed run writes "nan" (or "-nan"): it counts as a violation (1e9).
  s=$(awk -v f="$vfac" -v fl="$vfloor" '!/^#/ {b = f * ($7 > fl ? $7 : fl);
        r = ($11 ~ /nan|inf/) ? 1e9 : $11 / b; if (r > w) w = r}
        END {printf "%.3g", w; exit !(w < 1)}' "$runs"); rc=$?
  check "$tag: fastest grain / ($vfac x max(v, $vfloor m/s)) = $s < 1" '[ $rc = 0 ]'
  s=$(awk -v t="$tol" '!/^#/ {for (k = 14; k <= 16; k++) v[$1, $3, k] = $k; n[$3] = 1}
        END {w = 0; for (c in n) for (k = 14; k <= 16; k++) {
             if (v[0, c, k] ~ /nan|inf/ || v[1, c, k] ~ /nan|inf/) d = 1e9;
             else d = v[0, c, k] - v[1, c, k];
             if (d < 0) d = -d; if (d > w) w = d}
             printf "%.3g", w; exit !(w <= t)}' "$runs"); rc=$?
  check "$tag: default vs reference (${EXTREME_REF:-model.dt_factor=0.01 model.eta_factor=0.05}): largest outcome difference $s <= $tol" '[ $rc = 0 ]'
}
