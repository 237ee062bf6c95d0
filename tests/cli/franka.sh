# The 36 real Franka demonstrations of data/robotasks/ (issue 3): fit each with cdmp-fit, rerun it
# with cdmp-run and compare with the recording by quat-diff --json. Target on every demo: RMS
# orientation error <= 0.5 degree and RMS position error <= 1 mm.
#
# Options: positions in cm are fitted in metres (--position-scale 0.01) and written back in cm
# for the comparison (cdmp-run --position-scale 100); the documented smoothing default; N = 100
# basis functions for these 16.65 s movements (N = 50 also meets the target, with RMS up to
# 0.39 degree; the orientation error is set by N down to a floor of ~0.1 degree that the
# stair-stepped recordings themselves impose); RK4 on the recording's own 60 Hz grid, whose
# integration error is negligible here (Euler at 1 ms gives the same errors to 0.01 degree).
source "$CDMP_SOURCE_DIR/tests/cli/lib.sh"

data="$CDMP_SOURCE_DIR/data/robotasks"
tasks="openbox bottle2shelf platestandingtolying pouring"
dt=0.016666666666666666 # 1/60 s, the nominal sample period of the recordings

for task in $tasks; do
  [ -s "$data/$task.csv" ] || fail "missing $data/$task.csv"
  cdmp-fit "$data/$task.csv" --position-scale 0.01 -N 100 -o "$task.json"
  cdmp-run "$task.json" --integrator rk4 --dt "$dt" --position-scale 100 --no-derivatives \
    -o "$task.run.csv"
  # A = the recording, so the errors are taken at its samples.
  quat-diff "$data/$task.csv" "$task.run.csv" --json >"$task.diff.json" ||
    fail "quat-diff failed on $task"
done

# One line per demo (RMS and max; degrees and mm), a summary per task, and the verdict.
# shellcheck disable=SC2086
python3 - $tasks <<'EOF'
import json, math, sys
deg = 180 / math.pi
mm_per_cm = 10  # the comparison runs in the recording's centimetres
failures, demos = [], 0
print(f"{'task':22s} {'demo':>4s} {'rms deg':>8s} {'max deg':>8s} {'rms mm':>8s} {'max mm':>8s}")
for task in sys.argv[1:]:
    report = json.load(open(task + ".diff.json"))
    if len(report["demos"]) != 9:
        failures.append(f"{task}: {len(report['demos'])} demos compared, expected 9")
    worst = [0.0, 0.0, 0.0, 0.0]
    for d in report["demos"]:
        demos += 1
        row = [d["orientation_rad"]["rms"] * deg, d["orientation_rad"]["max"] * deg,
               d["position_m"]["rms"] * mm_per_cm, d["position_m"]["max"] * mm_per_cm]
        worst = [max(a, b) for a, b in zip(worst, row)]
        print(f"{task:22s} {d['name']:>4s} " + " ".join(f"{v:8.4f}" for v in row))
        if not row[0] <= 0.5:
            failures.append(f"{task} demo {d['name']}: RMS orientation error {row[0]:.3f} deg > 0.5")
        if not row[2] <= 1.0:
            failures.append(f"{task} demo {d['name']}: RMS position error {row[2]:.3f} mm > 1")
    print(f"{task:22s} {'all':>4s} " + " ".join(f"{v:8.4f}" for v in worst))
if demos != 36:
    failures.append(f"{demos} demos compared, expected 36")
for f in failures:
    print("FAIL:", f, file=sys.stderr)
sys.exit(1 if failures else 0)
EOF
echo "franka: all 36 demos within RMS 0.5 degree and 1 mm"
