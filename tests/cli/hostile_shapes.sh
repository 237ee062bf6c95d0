#!/usr/bin/env bash
# Hostile inputs in the shapes real users bring them (spreadsheets, ROS exports, devices, DMP
# files edited by hand), each found by a review of the built tools: one clear line naming the
# file, a non-zero exit, no output, and nothing of the input silently dropped.
source "$(dirname "${BASH_SOURCE[0]}")/lib.sh"

make-synthetic slerp --truth 30 --rate 50 --translation 0.1,0,0 --no-derivatives \
  --no-provenance -o good.csv
[ "$(head -n 1 good.csv)" = "demo,t,px,py,pz,qw,qx,qy,qz,s0" ] || fail "good.csv's columns changed"
cdmp-fit --no-provenance good.csv -o good.json

# A header field left empty (a spreadsheet's trailing separator) names no column: empty fields
# under it are read as before, a value under it is an error naming the line and the field (it
# was dropped without a word), and two such fields are not "a column named twice".
sed 's/$/,/' good.csv >trailing.csv
expect_status 0 cdmp-fit --no-provenance trailing.csv -o trailing.json
cmp good.json trailing.json || fail "a trailing empty column changed the DMP"
sed 's/$/,,/' good.csv >trailing2.csv
expect_status 0 cdmp-fit --no-provenance trailing2.csv -o trailing2.json
cmp good.json trailing2.json || fail "two trailing empty columns changed the DMP"
awk 'NR == 1 { print $0 ","; next } { print $0 ",1" }' good.csv >unnamed_value.csv
for tool in "cdmp-fit unnamed_value.csv -o out.json" "quat-diff unnamed_value.csv good.csv"; do
  # shellcheck disable=SC2086
  expect_status "$([ "${tool%% *}" = quat-diff ] && echo 2 || echo 1)" $tool
  expect_err_match "^${tool%% *}: error: unnamed_value\.csv:2: field 11 holds '1' but its column has no name in the header"
done
[ ! -e out.json ] || fail "cdmp-fit wrote out.json for a file it refused"
# The leading unnamed column pandas writes for its index holds values: skipped when asked.
awk '{ print (NR == 1 ? "" : NR - 2) "," $0 }' good.csv >index_column.csv
expect_status 1 cdmp-fit index_column.csv -o out.json
expect_err_match "index_column\.csv:2: field 1 holds '0' but its column has no name"
expect_status 0 cdmp-fit --no-provenance --ignore-columns all index_column.csv -o index.json
cmp good.json index.json || fail "--ignore-columns all read another DMP from index_column.csv"

echo "hostile_shapes: all checks passed"
