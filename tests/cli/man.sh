#!/usr/bin/env bash
# Man pages: every page in man/ passes mandoc's lint at warning level, its generated OPTIONS
# section matches the tool's option table, every tool has a section-1 page with the sections
# conventions.md asks for, and every long option in a tool's --help (and
# in the --help of each subcommand) is documented in its page; an option the page documents
# but --help does not know is reported too (a stale page).
source "$(dirname "${BASH_SOURCE[0]}")/lib.sh"
tools=(cdmp-fit cdmp-run lwr-generalize quat-diff make-synthetic cdmp-plot)
mandir="$CDMP_SOURCE_DIR/man"

pages=("$mandir"/*.[1-9])
[ "${#pages[@]}" -ge 6 ] || fail "expected a page per tool and cdmp-formats.5 in man/, found ${#pages[@]}"
for page in "${pages[@]}"; do
  mandoc -Tlint -Wwarning "$page" >lint.txt 2>&1 || { cat lint.txt >&2; fail "$page: mandoc -Tlint -Wwarning"; }
  mandoc -Tutf8 "$page" >rendered.txt || fail "$page does not render"
  [ -s rendered.txt ] || fail "$page renders empty"
done
[ -f "$mandir/cdmp-formats.5" ] || fail "man/cdmp-formats.5 is missing"

# No drift: each page's OPTIONS section (between its marker comments) is what
# scripts/gen-man-options.py makes from the built tool's option table, defaults and ranges included.
paths=()
for tool in "${tools[@]}"; do paths+=("$CDMP_BIN/$tool"); done
python3 "$CDMP_SOURCE_DIR/scripts/gen-man-options.py" --pages "$mandir" --out gen "${paths[@]}" ||
  fail "scripts/gen-man-options.py failed"
for tool in "${tools[@]}"; do
  diff -u "$mandir/$tool.1" "gen/$tool.1" >drift.txt ||
    { cat drift.txt >&2; fail "man/$tool.1: OPTIONS differs from $tool's options; run cmake --build <build> --target man-options"; }
done

# The long options of a --help text, one a line.
long_options() { grep -oE -- '(^|[ ,])--[a-z][a-z0-9-]*' | sed 's/^[ ,]*//' | sort -u; }

for tool in "${tools[@]}"; do
  page="$mandir/$tool.1"
  [ -f "$page" ] || fail "$tool has no man page man/$tool.1"
  for section in NAME SYNOPSIS DESCRIPTION OPTIONS "EXIT STATUS" EXAMPLES "SEE ALSO"; do
    grep -qx "\.Sh $section" "$page" || fail "$page has no $section section"
  done
  # --help of the tool and of its subcommands (from the tool's own option table).
  "$tool" --help >help.txt || fail "$tool --help failed"
  "$tool" --cdmp-options-json >opts.json
  for sub in $(python3 -c 'import json,sys; print(" ".join(s["name"] for s in json.load(open(sys.argv[1]))["subcommands"]))' opts.json); do
    "$tool" "$sub" --help >>help.txt || fail "$tool $sub --help failed"
    grep -qE "^\.(Cm|Ic) $sub( |$)" "$page" || fail "$page does not document the subcommand $sub"
  done
  long_options <help.txt >in-help.txt
  [ -s in-help.txt ] || fail "$tool --help lists no long options"
  while read -r option; do
    # mdoc writes --name as `Fl \-name` (or `Fl -name`).
    grep -qE -- "Fl \\\\?${option#-}([^a-z0-9-]|$)" "$page" || fail "$page does not document $option"
  done <in-help.txt
  # Options the page documents that --help does not know.
  grep -oE -- 'Fl \\?-[a-z][a-z0-9-]*' "$page" | sed -E 's/^Fl \\?/-/' | sort -u >in-page.txt
  stale=$(comm -23 in-page.txt in-help.txt)
  [ -z "$stale" ] || fail "$page documents options $tool --help does not have: $stale"
done
echo "man: all checks passed"
