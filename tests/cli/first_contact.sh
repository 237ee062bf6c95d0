# Help and first contact (issue 13, item 10) and quaternion order on output (item 9): every
# --help ends by naming the tool's man page and cdmp-formats(5); every option with a fixed set of
# values shows its default; a tool about to read stdin from a terminal says so; HDF5 is never
# written to a terminal; --quat-order xyzw orders the quaternions a tool writes (columns named
# accordingly, HDF5 saying so in its root attribute) and those it takes on the command line.
source "$CDMP_SOURCE_DIR/tests/cli/lib.sh"

tools="cdmp-fit cdmp-run lwr-generalize quat-diff make-synthetic cdmp-plot"

# --help: the last non-blank line names the man page and the formats page.
for tool in $tools; do
  "$tool" --help >help.txt
  last=$(grep -v '^[[:space:]]*$' help.txt | tail -n 1)
  case "$last" in
    *"man 5 cdmp-formats"*) ;;
    *) fail "$tool --help ends with '$last', not with the man pages" ;;
  esac
  grep -q "man $tool " help.txt || fail "$tool --help does not name 'man $tool'"
done
make-synthetic slerp --help | grep -q "man 5 cdmp-formats" ||
  fail "make-synthetic slerp --help does not name the man pages"

# Every option with choices shows a default (the option table --help is made from).
for tool in $tools; do
  "$tool" --cdmp-options-json >options.json
  missing=$(jq -r '[.. | objects | select((.choices? // []) | length > 0)
                    | select(.default == null or .default == "") | .long] | join(" ")' options.json)
  [ -z "$missing" ] || fail "$tool: enumerated options without a shown default: $missing"
done

# in_terminal CMD: runs CMD (a shell command line) with stdin, stdout and stderr on a
# pseudo-terminal (util-linux script; its stdin at end of file sends the terminal's end of
# file); what the terminal showed goes to tty.txt, the command's status is returned.
in_terminal() {
  local status=0
  script -qec "$1" /dev/null </dev/null >tty.txt 2>&1 || status=$?
  return "$status"
}

make-synthetic slerp --count 1 --angle-min 60 --angle-max 60 --rate 100 --no-provenance \
  -o demo.csv
cdmp-fit --no-provenance demo.csv -o demo.json

# A tool about to read stdin from a terminal says so, once; from a pipe or a file it does not.
status=0
in_terminal "cdmp-fit -o out.json" || status=$?
[ "$status" -ne 0 ] || fail "cdmp-fit of an empty terminal input succeeded"
grep -q "cdmp-fit: note: reading standard input from the terminal" tty.txt ||
  { cat tty.txt >&2; fail "cdmp-fit on a terminal's stdin gave no notice"; }
[ "$(grep -c 'reading standard input' tty.txt)" -eq 1 ] || fail "the notice came more than once"
[ ! -e out.json ] || fail "a failed read left out.json"
expect_status 0 cdmp-fit --no-provenance -o piped.json <demo.csv
if grep -q 'reading standard input' last.err; then fail "notice for stdin from a file"; fi
cmp -s piped.json demo.json || fail "cdmp-fit from stdin differs from cdmp-fit of the file"

# HDF5 is never written to a terminal: exit 2, one line suggesting -o; CSV still is.
status=0
in_terminal "cdmp-run demo.json --format hdf5" || status=$?
[ "$status" -eq 2 ] || { cat tty.txt >&2; fail "cdmp-run --format hdf5 to a terminal: $status"; }
grep -q "cdmp-run: error: <stdout> is a terminal: not writing hdf5 (binary) to it; give an output file (-o FILE)" tty.txt ||
  { cat tty.txt >&2; fail "no message for HDF5 to a terminal"; }
if LC_ALL=C grep -aq $'\x89HDF' tty.txt; then fail "HDF5 bytes reached the terminal"; fi
status=0
in_terminal "make-synthetic slerp --count 2 --format hdf5" || status=$?
[ "$status" -eq 2 ] || fail "make-synthetic --format hdf5 to a terminal: status $status"
in_terminal "cdmp-run demo.json --dt 0.02" || fail "cdmp-run's CSV to a terminal failed"
grep -q '^demo,t,px,py,pz,qw,qx,qy,qz' tty.txt || { cat tty.txt >&2; fail "no CSV on the terminal"; }
# To a file or a pipe it is written as before.
cdmp-run --no-provenance demo.json --format hdf5 >piped.h5
cdmp-run --no-provenance demo.json --format hdf5 | cat >pipe.h5
cmp -s piped.h5 pipe.h5 || fail "HDF5 through a pipe differs from HDF5 to a file"
expect_status 0 quat-diff piped.h5 <(cdmp-run --no-provenance demo.json) --tolerance-rad 0 --tolerance-m 0

# --quat-order xyzw on output: the same numbers, the columns named and ordered x,y,z,w.
cdmp-run --no-provenance demo.json --dt 0.01 -o wxyz.csv
cdmp-run --no-provenance demo.json --dt 0.01 --quat-order xyzw -o xyzw.csv
head -n 1 xyzw.csv | grep -q '^demo,t,px,py,pz,qx,qy,qz,qw,' || fail "xyzw header: $(head -n 1 xyzw.csv)"
# Reordered by hand, xyzw.csv is wxyz.csv byte for byte.
awk -F, -v OFS=, '{ w = $9; $9 = $8; $8 = $7; $7 = $6; $6 = w; print }' xyzw.csv >back.csv
cmp -s back.csv wxyz.csv || fail "the xyzw output is not the wxyz output reordered"
expect_status 0 quat-diff wxyz.csv xyzw.csv --tolerance-rad 0 --tolerance-m 0
# HDF5: the root attribute says xyzw, and the reader takes it back to the same trajectory.
cdmp-run --no-provenance demo.json --dt 0.01 --quat-order xyzw -o xyzw.h5
py=$(python_with_h5py)
order=$("$py" -c 'import h5py, sys; print(h5py.File(sys.argv[1])["/"].attrs["quaternion_order"])' xyzw.h5)
[ "$order" = xyzw ] || fail "HDF5 quaternion_order is '$order'"
expect_status 0 quat-diff wxyz.csv xyzw.h5 --tolerance-rad 0 --tolerance-m 0

# --goal-orientation and --start-orientation in x,y,z,w under --quat-order xyzw.
cdmp-run --no-provenance demo.json --dt 0.01 --goal-orientation 0.9,0.1,0.3,0.3 \
  --start-orientation 1,0,0,0 -o goal_wxyz.csv
cdmp-run --no-provenance demo.json --dt 0.01 --quat-order xyzw --goal-orientation 0.1,0.3,0.3,0.9 \
  --start-orientation 0,0,0,1 -o goal_xyzw.csv
expect_status 0 quat-diff goal_wxyz.csv goal_xyzw.csv --tolerance-rad 0 --tolerance-m 0
# The same four numbers read in the other order are another goal: the option is not ignored.
cdmp-run --no-provenance demo.json --dt 0.01 --goal-orientation 0.1,0.3,0.3,0.9 -o goal_other.csv
expect_status 1 quat-diff goal_wxyz.csv goal_other.csv --tolerance-rad 1e-3 --tolerance-m 1
expect_status 2 cdmp-run demo.json --quat-order zyxw
expect_err_match "^cdmp-run: error: --quat-order.*wxyz.*xyzw"

# make-synthetic: --start in x,y,z,w and the output in x,y,z,w.
make-synthetic slerp --count 1 --angle-min 30 --angle-max 30 --no-provenance \
  --start 0.8,0,0.6,0 -o start_wxyz.csv
make-synthetic slerp --count 1 --angle-min 30 --angle-max 30 --no-provenance \
  --quat-order xyzw --start 0,0.6,0,0.8 -o start_xyzw.csv
head -n 1 start_xyzw.csv | grep -q ',qx,qy,qz,qw,' || fail "make-synthetic xyzw header"
expect_status 0 quat-diff start_wxyz.csv start_xyzw.csv --tolerance-rad 0 --tolerance-m 0

# lwr-generalize: --quat-order also orders the --trajectory output.
make-synthetic slerp --count 5 --angle-min 10 --angle-max 50 --rate 100 --no-provenance \
  -o db.csv
lwr-generalize db.csv --query 30 --no-provenance -o gen.json --trajectory gen_wxyz.csv
lwr-generalize db.csv --query 30 --no-provenance --quat-order xyzw -o gen2.json \
  --trajectory gen_xyzw.csv
head -n 1 gen_xyzw.csv | grep -q ',qx,qy,qz,qw' || fail "lwr-generalize xyzw header"
cmp -s gen.json gen2.json || fail "--quat-order changed the generalized DMP"
expect_status 0 quat-diff gen_wxyz.csv gen_xyzw.csv --tolerance-rad 0 --tolerance-m 0
# ... and --start-orientation (issue 15's start adaptation) in its order.
lwr-generalize db.csv --query 30 --no-provenance --start-orientation 0.8,0.2,-0.4,0.4 -o s1.json
lwr-generalize db.csv --query 30 --no-provenance --quat-order xyzw \
  --start-orientation 0.2,-0.4,0.4,0.8 -o s2.json
cmp -s s1.json s2.json || fail "--start-orientation in x,y,z,w differs from w,x,y,z"
lwr-generalize db.csv --query 30 --no-provenance --start-orientation 0.2,-0.4,0.4,0.8 -o s3.json
if cmp -s s1.json s3.json; then fail "--start-orientation ignored its order"; fi
echo "first_contact: ok"
