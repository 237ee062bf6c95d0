#!/usr/bin/env bash
# No function of the C++ sources is over about 100 lines (ARCHITECTURE.md), checked by
# function_length.py over the source tree; and the checker itself reports a generated 104-line
# function and passes a 98-line one, so a pass means something.
source "$(dirname "${BASH_SOURCE[0]}")/lib.sh"
checker="$CDMP_SOURCE_DIR/tests/cli/function_length.py"

python3 "$checker" "$CDMP_SOURCE_DIR" >lengths.out || { cat lengths.out >&2; fail "functions over 100 lines"; }

# body LINES: the statements of a function body that makes the whole function LINES lines long.
body() {
  local i
  for ((i = 0; i < $1 - 2; ++i)); do echo "  x += $i;"; done
}
mkdir -p tree/src/core tree/tools/a
{
  echo "int long_one(int x) {"; body 104; echo "}"
  echo "int short_one(int x) {"; body 98; echo "}"
} >tree/src/core/f.cpp
{
  echo "struct S {"; echo "  int member(int x) const {"; body 104; echo "  }"; echo "};"
} >tree/tools/a/g.cpp
status=0
python3 "$checker" tree >tree.out || status=$?
[ "$status" = 1 ] || fail "the checker passed a tree with a 104-line function (status $status)"
grep -q "^src/core/f.cpp:1: long_one is 104 lines$" tree.out || { cat tree.out >&2; fail "long_one missed"; }
grep -q "^tools/a/g.cpp:2: member is 104 lines$" tree.out || { cat tree.out >&2; fail "member missed"; }
if grep -q short_one tree.out; then cat tree.out >&2; fail "the checker refused a 98-line function"; fi
echo "function_length: all checks passed"
