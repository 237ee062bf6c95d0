# Quaternion hygiene (issue 13, item 3): quaternions within --norm-tolerance (default 1e-2) of
# unit norm are normalized on reading, with one note per input giving how many and the largest
# deviation (-q silences it where a tool has it); beyond it they are refused, and the message
# names the place, the norm and the option. Unit quaternions give no note and the same outputs.
source "$CDMP_SOURCE_DIR/tests/cli/lib.sh"

make-synthetic slerp --count 3 --rate 100 --no-provenance -o db.csv --query-table q.csv
rows=$(grep -vc '^demo,' db.csv)

# scaled IN OUT FACTOR [FORMAT]: IN with every quaternion multiplied by FACTOR, its components
# printed with FORMAT (default: as Python's repr, which reads back as the same double).
scaled() {
  python3 - "$@" <<'PY'
import csv, sys
src, dst, factor = sys.argv[1], sys.argv[2], float(sys.argv[3])
fmt = sys.argv[4] if len(sys.argv) > 4 else None
with open(src) as f:
    rows = list(csv.reader(f))
head = rows[0]
cols = [head.index(c) for c in ("qw", "qx", "qy", "qz")]
for row in rows[1:]:
    for c in cols:
        v = float(row[c]) * factor
        row[c] = (fmt % v) if fmt else repr(v)
with open(dst, "w", newline="") as f:
    csv.writer(f, lineterminator="\n").writerows(rows)
PY
}

# Unit quaternions: no note, and the DMP file is what it always was.
expect_status 0 cdmp-fit --no-provenance db.csv -o plain.json
[ ! -s last.err ] || { cat last.err >&2; fail "a file of unit quaternions gave a note"; }

# Off by 1.5e-6 (a downsampled recording): read normalized, one note with the count.
scaled db.csv off.csv 1.0000015
expect_status 0 cdmp-fit --no-provenance off.csv -o off.json
expect_err_match "^cdmp-fit: note: off\.csv: $rows quaternions normalized \(largest \| \|q\| - 1 \| 1\.5e-06\)$"
cdmp-run --no-provenance plain.json -o plain.rollout.csv
cdmp-run --no-provenance off.json -o off.rollout.csv
expect_status 0 quat-diff plain.rollout.csv off.rollout.csv --tolerance-rad 1e-9 --tolerance-m 1e-9

# lwr-generalize says it too, and -q silences it.
expect_status 0 lwr-generalize --no-provenance off.csv --query-table q.csv --query 45 -o g.json
grep -Eq "^lwr-generalize: note: off\.csv: $rows quaternions normalized" last.err ||
  { cat last.err >&2; fail "lwr-generalize gave no note"; }
expect_status 0 lwr-generalize --no-provenance off.csv --query-table q.csv --query 45 -q -o g.json
[ ! -s last.err ] || { cat last.err >&2; fail "lwr-generalize -q printed on stderr"; }

# quat-diff: one note per input that needed it.
expect_status 0 quat-diff off.csv db.csv --tolerance-rad 1e-9
expect_err_match "^quat-diff: note: off\.csv: $rows quaternions normalized"
scaled db.csv other.csv 0.9999995
expect_status 0 quat-diff off.csv other.csv --tolerance-rad 1e-9
[ "$(wc -l <last.err)" -eq 2 ] || { cat last.err >&2; fail "quat-diff: expected two notes"; }
grep -q '^quat-diff: note: other\.csv: .*(largest | |q| - 1 | 5e-07)$' last.err ||
  { cat last.err >&2; fail "quat-diff: no note for B"; }

# Float32 sensors: quaternions printed with 7 significant digits fit.
scaled db.csv float32.csv 1 '%.7g'
expect_status 0 cdmp-fit --no-provenance float32.csv -o float32.json
expect_err_match "^cdmp-fit: note: float32\.csv: [0-9]+ quaternions normalized \(largest \| \|q\| - 1 \| [0-9.]+e-0[78]\)$"

# Off by 0.02: refused at the default, naming the line and the norm and the option; accepted
# with a larger tolerance.
scaled db.csv far.csv 1.02
expect_status 1 cdmp-fit far.csv -o /dev/null
expect_err_match "^cdmp-fit: error: far\.csv:2: quaternion norm 1\.02 is not 1 \(tolerance 0\.01; a larger --norm-tolerance normalizes it\)$"
expect_status 2 quat-diff far.csv db.csv
expect_err_match "^quat-diff: error: far\.csv:2: quaternion norm 1\.02 "
expect_status 0 cdmp-fit --no-provenance --norm-tolerance 0.05 far.csv -o far.json
expect_err_match "^cdmp-fit: note: far\.csv: $rows quaternions normalized \(largest \| \|q\| - 1 \| 0\.02\)$"
expect_status 2 cdmp-fit --norm-tolerance -1 far.csv -o /dev/null

# Opposite signs stay the same orientation: a demo whose second half is -q fits as before.
python3 - <<'PY'
import csv
rows = list(csv.reader(open("db.csv")))
head = rows[0]
cols = [head.index(c) for c in ("qw", "qx", "qy", "qz")]
for k, row in enumerate(rows[1:]):
    if k % 2:
        for c in cols:
            row[c] = repr(-float(row[c]))
csv.writer(open("flipped.csv", "w", newline=""), lineterminator="\n").writerows(rows)
PY
expect_status 0 cdmp-fit --no-provenance flipped.csv -o flipped.json
[ ! -s last.err ] || { cat last.err >&2; fail "sign flips gave a note"; }
echo "quat_hygiene: ok"
