#!/usr/bin/env bash
# The experiments of experiments/ at reduced size (fewer demos, a coarser database rate), run by
# their Makefiles with the built tools, and checked on the numbers they write (not the pictures):
# unit norm, the targets of the generalization issue, and the edge effect of the paper's Fig. 4.
source "$(dirname "${BASH_SOURCE[0]}")/lib.sh"
exp="$CDMP_SOURCE_DIR/experiments"
touch stamp

# results.csv of the simulation: method,bw_factor,bandwidth_deg,query,angle_deg,where,max_err_rad,norm_dev
targets=table
command -v gnuplot >/dev/null && targets=all
make -s -C "$exp/simulation" -j2 BIN="$CDMP_BIN" OUT="$CDMP_TMP/sim" COUNT=6 RATE=100 FIG3_QUERY=2 \
  $targets >sim.out 2>sim.err || { cat sim.err >&2; fail "simulation experiment failed"; }
res="$CDMP_TMP/sim/results.csv"
[ -s "$res" ] || fail "no $res"
grep -q '^Max orientation error' sim.out || fail "the simulation printed no table"
rows=$(awk 'NR > 1' "$res" | wc -l)
[ "$rows" -eq 45 ] || fail "expected 45 rows (3 methods x 3 bandwidths x 5 queries), got $rows"

# Worst error of one method at one bandwidth among the interior or the edge queries.
worst() { awk -F, -v m="$1" -v f="$2" -v w="$3" 'NR > 1 && $1 == m && $2 == f && $6 == w && $7 > x { x = $7 } END { print x + 0 }' "$res"; }
le() { awk -v a="$1" -v b="$2" 'BEGIN { exit !(a <= b) }'; }

awk -F, 'NR > 1 && !($8 <= 1e-12) { print; bad = 1 } END { exit bad }' "$res" ||
  fail "a generalized quaternion is off unit norm by more than 1e-12"
awk -F, 'NR > 1 && !($7 > 0 && $7 < 1) { print; bad = 1 } END { exit bad }' "$res" ||
  fail "an error that is not a small positive number"

ci=$(worst constant 2 interior)
le "$ci" 1e-3 || fail "locally constant, default bandwidth: interior max error $ci > 1e-3 rad"
for f in 1.5 2 3; do
  li=$(worst linear $f interior); lei=$(worst linear $f edge)
  le "$li" 1e-3 || fail "locally linear, ${f}x: interior max error $li > 1e-3 rad"
  le "$lei" 1e-3 || fail "locally linear, ${f}x: edge max error $lei > 1e-3 rad"
  le "$lei" "$(awk -v a="$li" 'BEGIN { print 2 * a }')" || fail "locally linear, ${f}x: edge $lei not within 2x of interior $li"
done
# The paper's Fig. 4: with the locally constant model at the wider bandwidths the edge queries are
# about an order of magnitude worse than the interior ones.
for f in 2 3; do
  ce=$(worst constant $f edge); ci=$(worst constant $f interior)
  le "$(awk -v a="$ci" 'BEGIN { print 5 * a }')" "$ce" || fail "locally constant, ${f}x: edge $ce is not well above interior $ci"
done

if [ "$targets" = all ]; then
  for f in fig2-quaternions fig3-difference-vectors fig4-errors fig-methods; do
    head -c 8 "$CDMP_TMP/sim/$f.png" | od -An -c | grep -q 'P   N   G' || fail "$f.png is not a PNG"
    grep -q '<svg' "$CDMP_TMP/sim/$f.svg" || fail "$f.svg is not an SVG"
  done
fi

# The valve experiment at a coarser rate. results.csv: method,query,angle_deg,nearest,tau_s,
# max_ori_rad,max_pos_m,start_ori_rad,start_pos_m,norm_dev
make -s -C "$exp/valve" -j2 BIN="$CDMP_BIN" OUT="$CDMP_TMP/valve" RATE=100 \
  $targets >valve.out 2>valve.err || { cat valve.err >&2; fail "valve experiment failed"; }
vres="$CDMP_TMP/valve/results.csv"
grep -q '^Valve turning' valve.out || fail "the valve experiment printed no table"
rows=$(awk 'NR > 1' "$vres" | wc -l)
[ "$rows" -eq 32 ] || fail "expected 32 valve rows (3 methods and the nearest demo x 8 queries), got $rows"
awk -F, 'NR > 1 && !($10 <= 1e-12) { print; bad = 1 } END { exit bad }' "$vres" ||
  fail "a valve rollout is off unit norm by more than 1e-12"
vworst() { awk -F, -v m="$1" -v c="$2" 'NR > 1 && $1 == m && $c > x { x = $c } END { print x + 0 }' "$vres"; }
# The start pose decides where the hand grasps the handle: locally linear regression finds it to
# the level of the demos' noise and tremor (a few mrad), far better than the locally constant
# model (biased where the neighbours are not symmetric about the query) or the nearest demo.
ls=$(vworst linear 8); cs=$(vworst constant 8); ns=$(vworst nearest 8)
le "$ls" 0.01 || fail "valve, locally linear: start orientation error $ls > 0.01 rad"
le "$(awk -v a="$ls" 'BEGIN { print 5 * a }')" "$cs" || fail "valve: linear start error $ls not well below constant $cs"
le "$(awk -v a="$ls" 'BEGIN { print 5 * a }')" "$ns" || fail "valve: linear start error $ls not well below nearest demo $ns"
if [ "$targets" = all ]; then
  for f in fig6-orientation fig8-difference-vectors fig9-positions fig-errors; do
    head -c 8 "$CDMP_TMP/valve/$f.png" | od -An -c | grep -q 'P   N   G' || fail "$f.png is not a PNG"
    grep -q '<svg' "$CDMP_TMP/valve/$f.svg" || fail "$f.svg is not an SVG"
  done
fi

# Nothing was written into the source tree.
new=$(find "$exp" -newer stamp -type f -print -quit)
[ -z "$new" ] || fail "the experiments wrote into the source tree: $new"
echo "experiments: ok"
