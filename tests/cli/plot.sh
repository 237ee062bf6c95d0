#!/usr/bin/env bash
# cdmp-plot (issue 17): PNG, PDF and SVG outputs are valid images of the size asked for, an SVG
# draws one curve per demo asked for, the text output has axes and curve marks, --script re-runs
# with gnuplot alone, every input kind is drawn, and bad inputs (a missing or corrupt file, an
# unknown view, too many curves, gnuplot missing or failing) exit non-zero with one line and leave
# no output behind.
source "$CDMP_SOURCE_DIR/tests/cli/lib.sh"
command -v gnuplot >/dev/null || fail "gnuplot is not installed (Debian: apt-get install gnuplot-nox)"

make-synthetic slerp --count 3 --rate 100 --no-provenance -o db.csv
cdmp-fit --no-provenance db.csv -o db.json

# curves FILE.svg: the curves of the first panel (gnuplot names each plot's group
# gnuplot_plot_<curve><panel letter>; the legend's sample repeats the id).
curves() { grep -oE '<g id="gnuplot_plot_[0-9]+a"' "$1" | sort -u | wc -l; }

# PNG: signature, width and height of its IHDR chunk (bytes 16-23, big-endian), a plausible size.
expect_status 0 cdmp-plot db.csv --size 800,600 -o db.png
[ "$(head -c 8 db.png | od -An -tx1 | tr -d ' \n')" = 89504e470d0a1a0a ] || fail "db.png is not a PNG"
[ "$(od -An -j16 -N8 -tu1 db.png | awk '{ print $1*16777216 + $2*65536 + $3*256 + $4, $5*16777216 + $6*65536 + $7*256 + $8 }')" = "800 600" ] ||
  fail "db.png is not 800 x 600"
[ "$(stat -c %s db.png)" -gt 20000 ] || fail "db.png is implausibly small for eleven panels"

# PDF: signature and end.
expect_status 0 cdmp-plot db.json --what angle -o db.pdf
[ "$(head -c 5 db.pdf)" = "%PDF-" ] || fail "db.pdf does not start with %PDF-"
tail -c 64 db.pdf | grep -q '%%EOF' || fail "db.pdf does not end with %%EOF"

# SVG: as many curves as demos asked for, from trajectories and from DMPs.
expect_status 0 cdmp-plot db.csv --what position -o all.svg
[ "$(curves all.svg)" -eq 3 ] || fail "all.svg: $(curves all.svg) curves, expected 3"
expect_status 0 cdmp-plot db.json --demo demo_00 --demo demo_02 --what quaternion -o two.svg
[ "$(curves two.svg)" -eq 2 ] || fail "two.svg: $(curves two.svg) curves, expected 2"
grep -q 'demo_02' two.svg || fail "two.svg has no legend entry demo_02"
grep -q 'demo_01' two.svg && fail "two.svg draws demo_01, which --demo left out"
# Two files: each curve named by its file too.
expect_status 0 cdmp-plot db.csv db.json --demo demo_01 --what speed -o both.svg
[ "$(curves both.svg)" -eq 2 ] || fail "both.svg: $(curves both.svg) curves, expected 2"
grep -q 'db.json: demo_01' both.svg || fail "both.svg: no legend 'db.json: demo_01'"

# Text (no -o, stdout not a terminal): the frame of the axes and the marks of two curves.
expect_status 0 cdmp-plot db.csv --demo demo_00 --demo demo_01 --what position --size 100,30
grep -q -- '+-----' last.out || fail "the text plot has no axes"
grep -q '\*\*' last.out || fail "the text plot has no marks of the first curve"
grep -q '##' last.out || fail "the text plot has no marks of the second curve"
grep -q 'demo_01' last.out || fail "the text plot has no legend"
# By pipe: the trajectories on stdin.
cdmp-run db.json | cdmp-plot - --what path --terminal dumb >pipe.txt || fail "cdmp-run | cdmp-plot -"
grep -q -- '+-----' pipe.txt || fail "the text plot of stdin has no axes"

# --script: gnuplot alone draws the same figure again from it.
expect_status 0 cdmp-plot db.csv --what path -o path.png --script path.gp
grep -q '^\$m1 << EOD$' path.gp || fail "path.gp does not hold its data inline"
grep -q '^# command: cdmp-plot db.csv --what path -o path.png --script path.gp$' path.gp ||
  fail "path.gp does not say which command made it"
mv path.png first.png
(cd "$CDMP_TMP" && gnuplot path.gp) || fail "gnuplot path.gp failed"
cmp -s path.png first.png || fail "gnuplot path.gp does not draw what cdmp-plot drew"

# quat-diff --per-sample and lwr-generalize --difference-vectors, told by their headers.
cdmp-run db.json | quat-diff --per-sample err.csv - db.csv >/dev/null
expect_status 0 cdmp-plot err.csv -o err.svg
[ "$(curves err.svg)" -eq 3 ] || fail "err.svg: $(curves err.svg) curves, expected 3"
make-synthetic slerp --count 5 --rate 100 --no-provenance -o db5.h5
lwr-generalize db5.h5 --query 45 --difference-vectors dv.csv -o gen.json 2>/dev/null
expect_status 0 cdmp-plot dv.csv -o dv.svg
[ "$(curves dv.svg)" -eq 2 ] || fail "dv.svg: $(curves dv.svg) curves, expected demos and r(x)"
expect_status 2 cdmp-plot db.csv --what difference -o no.png
expect_err_match '^cdmp-plot: error: --what difference needs difference vectors'

# Bad inputs: one line, a non-zero status, no output file.
no_output() { [ ! -e "$1" ] || fail "$1 was left behind"; }
expect_status 1 cdmp-plot missing.csv -o out.png
expect_err_match '^cdmp-plot: error: .*missing\.csv'
no_output out.png
printf 'garbage\n1,2\n' >bad.csv
expect_status 1 cdmp-plot bad.csv -o out.png
expect_err_match '^cdmp-plot: error: bad\.csv:1: '
no_output out.png
printf 't,d_rad,d_m\n0,0.1,0\n0.1,x,0\n' >bad-err.csv
expect_status 1 cdmp-plot bad-err.csv -o out.png
expect_err_match "^cdmp-plot: error: bad-err\.csv:3: 'x' is not a finite number"
no_output out.png
printf '# made by hand\ndemo,t,d_rad,d_m\n' >empty-err.csv
expect_status 1 cdmp-plot empty-err.csv -o out.png
expect_err_match '^cdmp-plot: error: empty-err\.csv: nothing to draw'
no_output out.png
head -c 300 db.json >cut.json
expect_status 1 cdmp-plot cut.json -o out.png
expect_err_match '^cdmp-plot: error: cut\.json'
no_output out.png
expect_status 2 cdmp-plot db.csv --what position,bogus -o out.png
expect_err_match '^cdmp-plot: error: --what: bogus not in'
expect_status 2 cdmp-plot db.csv --max-curves 2 -o out.png
expect_err_match '^cdmp-plot: error: 3 curves to draw, more than --max-curves 2: pick demos with --demo'
expect_status 1 cdmp-plot db.csv --demo demo_99 -o out.png
expect_err_match "^cdmp-plot: error: db\.csv: no demo 'demo_99'"
expect_status 2 cdmp-plot db.csv -o out.jpg
expect_err_match '^cdmp-plot: error: -o .out\.jpg.: the extension'
expect_status 2 cdmp-plot db.csv --terminal png -o db.csv
expect_err_match "^cdmp-plot: error: output 'db\.csv' \(-o\) is the input"
expect_status 2 cdmp-plot db.csv --size 0,10 -o out.png
expect_err_match '^cdmp-plot: error: --size'
no_output out.png
no_output out.jpg

# gnuplot missing: the message names the Debian package; an existing output stays as it was.
echo old >kept.png
expect_status 1 env PATH=/nonexistent "$CDMP_BIN/cdmp-plot" db.csv -o kept.png
expect_err_match '^cdmp-plot: error: gnuplot is not installed .*apt-get install gnuplot-nox'
[ "$(cat kept.png)" = old ] || fail "kept.png changed although gnuplot was missing"
# gnuplot failing after half an image: its message on one line, nothing written.
mkdir -p fake
printf '#!/bin/sh\nprintf "\\211PNG half"\necho "line 3: invalid command" >&2\nexit 1\n' >fake/gnuplot
chmod +x fake/gnuplot
expect_status 1 env PATH="$CDMP_TMP/fake:$PATH" cdmp-plot db.csv -o out.png
expect_err_match '^cdmp-plot: error: gnuplot failed \(exit status 1\): line 3: invalid command$'
no_output out.png
ls -a | grep -q '^\.out\.png' && fail "a temporary file of out.png was left behind"

# Interrupted while gnuplot draws (SIGTERM: a background job of a script ignores SIGINT): the
# tool ends by the signal and leaves no output, not even a temporary one (gnuplot writes to an
# unlinked file; -o is written only after gnuplot succeeded).
printf '#!/bin/sh\necho $$ >"$CDMP_TMP/gnuplot.pid"\nprintf "\\211PNG start"\nexec sleep 30\n' >fake/gnuplot
env PATH="$CDMP_TMP/fake:$PATH" cdmp-plot db.csv -o slow.png 2>slow.err &
pid=$!
sleep 1
kill -TERM "$pid"
status=0
wait "$pid" || status=$?
kill "$(cat gnuplot.pid)" 2>/dev/null || true
[ "$status" -eq 143 ] || fail "cdmp-plot interrupted exited $status, expected 143 (SIGTERM)"
no_output slow.png
ls -a | grep -q '^\.slow\.png' && fail "a temporary file of slow.png was left behind"

# On a terminal: text as wide as the terminal; a binary image is refused there.
script -qe -c "stty cols 90; cdmp-plot db.csv --what position" tty.raw </dev/null >/dev/null ||
  fail "cdmp-plot on a terminal failed"
grep -q -- '+-----' tty.raw || fail "no text plot on the terminal"
width=$(tr -d '\r\f' <tty.raw | grep -v '^Script ' | awk '{ if (length($0) > w) w = length($0) } END { print w }')
[ "$width" -le 90 ] && [ "$width" -ge 80 ] || fail "the text plot is $width columns wide on a 90-column terminal"
status=0
script -qe -c "cdmp-plot db.csv --terminal png" tty2.raw </dev/null >/dev/null || status=$?
[ "$status" -eq 2 ] || fail "a PNG to a terminal exited $status, expected 2"
grep -q "cdmp-plot: error: <stdout> is a terminal: not writing a binary image" tty2.raw ||
  fail "a PNG to a terminal: no message"

echo "plot: ok"
