#!/usr/bin/env bash
# experiments/real-data at reduced size (one task, one query, two configurations), run by its
# Makefile with the built tools and checked on the numbers it writes: every demo generalized,
# every error finite and positive (the shape-only ones at most about the timed ones), and on
# pouring with the start-position query the Gaussian process with start adaptation at most 0.85x
# the nearest demo's timed orientation RMS (the README's table: 0.80x). The own-path reference
# (each left-out demo's own recording re-timed to the duration the others predict): finite, the
# same under every configuration, zero on pouring (its demos share one duration) and shape only
# (the demo itself), above zero timed on the valve stand-in (durations drawn per demo).
source "$(dirname "${BASH_SOURCE[0]}")/lib.sh"
exp="$CDMP_SOURCE_DIR/experiments"

make -s -C "$exp/real-data" BIN="$CDMP_BIN" OUT="$CDMP_TMP/real" TASKS=pouring KINDS=start \
  CONFIGS="paper gpr-start" VALVES=valve-angle VALVE_RATE=100 table >real.out 2>real.err ||
  { cat real.err >&2; fail "real-data experiment failed"; }
res="$CDMP_TMP/real/results.csv"
grep -q '^Leave-one-out, timed RMS error' real.out || fail "the experiment printed no table"
grep -q '^Leave-one-out, shape-only RMS error' real.out || fail "the experiment printed no shape table"
# dataset,config,demo,ok,ori_deg,pos_mm,nearest_ori_deg,...: 9 pouring + 8 valve demos, 2 configs
rows=$(awk 'NR > 1' "$res" | wc -l)
[ "$rows" -eq 34 ] || fail "expected 34 rows, got $rows"
awk -F, 'NR > 1 && !($4 == 1 && $5 > 0 && $5 < 90 && $6 > 0 && $7 > 0 && $11 > 0 && $13 > 0 && $13 <= 1.1 * $5 + 1 && $15 > 0) { print; bad = 1 } END { exit bad }' \
  "$res" || fail "a demo not generalized or an error that is not a small positive number"
# ...,own_path_ori_deg,own_path_pos_mm,own_path_shape_ori_deg,own_path_shape_pos_mm,
# own_path_timed_max_ori_rad,own_path_shape_max_ori_rad (columns 23-28)
[ "$(head -1 "$res" | awk -F, '{ print $23 "," $28 }')" = own_path_ori_deg,own_path_shape_max_ori_rad ] ||
  fail "results.csv has no own-path columns: $(head -1 "$res")"
awk -F, 'NR > 1 { for (c = 23; c <= 28; c++) if ($c !~ /^[0-9.e+-]+$/) { print; bad = 1 } } END { exit bad }' \
  "$res" || fail "an own-path error that is not a finite number"
awk -F, 'NR > 1 { k = $1 SUBSEP $3; o = $23 "," $24 "," $25 "," $26 "," $27 "," $28
  if ((k in seen) && seen[k] != o) { print; bad = 1 } seen[k] = o } END { exit bad }' "$res" ||
  fail "the own-path reference differs between configurations"
awk -F, 'NR > 1 && ($25 > 1e-9 || $26 > 1e-9 || $28 > 1e-9 || ($1 == "pouring-start" && ($23 > 1e-9 || $24 > 1e-9 || $27 > 1e-9))) { print; bad = 1 } END { exit bad }' \
  "$res" || fail "own-path not zero where the demo's duration is the one predicted, or shape only"
awk -F, '$1 == "valve-angle" && $27 > 0.001 { n++ } END { exit n != 16 }' "$res" ||
  fail "own-path: a valve demo whose duration the others predict to within 1 mrad of lag"
grep -q '^valve-angle  *own-path  *[0-9.]* ' real.out || fail "the table has no own-path row"
ratio=$(awk -F, '$1 == "pouring-start" && $2 == "gpr-start" { o += $5; n += $7 } END { print o / n }' "$res")
awk -v r="$ratio" 'BEGIN { exit !(r <= 0.85) }' ||
  fail "pouring, start query: gpr-start is $ratio x the nearest demo's orientation RMS (> 0.85)"
# make figures: one PNG per dataset, drawn by cdmp-plot, a legend entry per demo.
make -s -C "$exp/real-data" BIN="$CDMP_BIN" OUT="$CDMP_TMP/real" TASKS=pouring VALVES=valve-angle \
  VALVE_RATE=100 FIG_VIEWS=angle figures 2>fig.err || { cat fig.err >&2; fail "make figures failed"; }
for f in fig-pouring fig-valve-angle; do
  [ "$(head -c 8 "$CDMP_TMP/real/$f.png" | od -An -tx1 | tr -d ' \n')" = 89504e470d0a1a0a ] ||
    fail "$f.png is not a PNG"
done
echo "real_data: ok (pouring gpr-start ${ratio}x nearest)"
