# Column mapping (issue 13, item 5): --columns maps a file's column names to cdmp's, or names a
# preset (ros-pose: geometry_msgs/PoseStamped as `rostopic echo -p` and `ros2 topic echo --csv`
# write it, the header stamp in integer nanoseconds or in seconds and nanoseconds, combined
# exactly); an unknown column is an error naming it and the options, --ignore-columns skips it.
source "$CDMP_SOURCE_DIR/tests/cli/lib.sh"

make-synthetic slerp --count 1 --angle-min 90 --angle-max 90 --rate 100 \
  --translation 0.3,0,0 --no-derivatives --no-provenance -o demo.csv
cdmp-fit --no-provenance demo.csv -o demo.json

# The same samples under other names, in another order, with a gripper column.
[ "$(head -n 1 demo.csv)" = "demo,t,px,py,pz,qw,qx,qy,qz,s0" ] || fail "demo.csv's columns changed"
awk -F, 'BEGIN { OFS = "," }
  NR == 1 { print "demo,time,x,y,z,qx,qy,qz,qw,s0,gripper"; next }
  { print $1, $2, $3, $4, $5, $7, $8, $9, $6, $10, 0.5 }' demo.csv >renamed.csv
map=time=t,x=px,y=py,z=pz,qx=qx,qy=qy,qz=qz,qw=qw

expect_status 1 cdmp-fit renamed.csv -o /dev/null
expect_err_match "^cdmp-fit: error: renamed\.csv:1: unknown column 'time'; .*--columns 'time=COLUMN'.*--ignore-columns"
expect_status 1 cdmp-fit --columns "$map" renamed.csv -o /dev/null
expect_err_match "^cdmp-fit: error: renamed\.csv:1: unknown column 'gripper'; .*--ignore-columns"
expect_status 0 cdmp-fit --no-provenance --columns "$map" --ignore-columns gripper renamed.csv \
  -o renamed.json
cmp demo.json renamed.json || fail "the renamed columns fit another DMP"
expect_status 0 cdmp-fit --no-provenance --columns time=t,x=px,y=py,z=pz --ignore-columns all \
  renamed.csv -o renamed-all.json
cmp demo.json renamed-all.json || fail "--ignore-columns all changed the DMP"
# The other way round, cdmp's name first (t=time, as issue 13 writes it): the same DMP.
expect_status 0 cdmp-fit --no-provenance --columns t=time,px=x,py=y,pz=z --ignore-columns all \
  renamed.csv -o reversed.json
cmp demo.json reversed.json || fail "--columns t=time reads another DMP than time=t"
# repeated --columns add up
expect_status 0 cdmp-fit --no-provenance --columns time=t --columns x=px,y=py,z=pz \
  --ignore-columns gripper renamed.csv -o renamed-2.json
cmp demo.json renamed-2.json || fail "--columns given twice fits another DMP"
# The other tools take them too.
expect_status 0 quat-diff --columns "$map" --ignore-columns gripper renamed.csv demo.csv \
  --tolerance-rad 0 --tolerance-m 0
lwr-generalize --no-provenance demo.csv --query 90 --bandwidth 10 -o demo-gen.json -q
expect_status 0 lwr-generalize --no-provenance --columns "$map" --ignore-columns gripper \
  renamed.csv --query 90 --bandwidth 10 -o renamed-gen.json -q
cmp demo-gen.json renamed-gen.json || fail "lwr-generalize reads the renamed columns otherwise"

# Usage errors: a target that is not cdmp's, a name mapped twice, an unknown preset; two
# columns onto one.
expect_status 2 cdmp-fit --columns time=tt renamed.csv -o /dev/null
expect_err_match "^cdmp-fit: error: --columns: 'tt' is not a cdmp column"
# A mapping of a name the file lacks is harmless (the options apply to every input: quat-diff's
# other file has cdmp's names), but a misspelt name leaves the real column unknown.
expect_status 1 cdmp-fit --columns "${map/time=t/tmie=t}" --ignore-columns gripper renamed.csv \
  -o /dev/null
expect_err_match "^cdmp-fit: error: renamed\.csv:1: unknown column 'time'"
expect_status 2 cdmp-fit --columns time=t,time=px renamed.csv -o /dev/null
expect_err_match "^cdmp-fit: error: --columns: column 'time' is mapped twice"
expect_status 2 cdmp-fit --columns ros-twist renamed.csv -o /dev/null
expect_err_match "^cdmp-fit: error: --columns: 'ros-twist' is neither NAME=COLUMN nor a preset \(ros-pose, ros-transform\)"
expect_status 1 cdmp-fit --columns "$map,gripper=px" renamed.csv -o /dev/null
expect_err_match "^cdmp-fit: error: renamed\.csv:1: column 'px' appears twice \(fields 3 and 11\)"

# ROS 1: rostopic echo -p, stamps in integer nanoseconds (the receipt time %time is not the
# sample's); the same poses as a cdmp CSV with the stamps in decimal seconds, which the reader
# rounds correctly: the two must read the same, time stamps included (no interpolation).
cat >ros1.csv <<'CSV'
%time,field.header.seq,field.header.stamp,field.header.frame_id,field.pose.position.x,field.pose.position.y,field.pose.position.z,field.pose.orientation.x,field.pose.orientation.y,field.pose.orientation.z,field.pose.orientation.w
1702000000200000000,0,1702000000123456789,base_link,0.1,0.2,0.3,0.0,0.0,0.0,1.0
1702000000210000000,1,1702000000133456789,base_link,0.11,0.2,0.3,0.0,0.0,0.0499791692706783,0.998750260394966
1702000000220000000,2,1702000000143456789,base_link,0.12,0.2,0.3,0.0,0.0,0.0998334166468282,0.995004165278026
1702000000230000000,3,1702000000153456789,base_link,0.13,0.2,0.3,0.0,0.0,0.149438132473599,0.988771077936042
1702000000240000000,4,1702000000163456789,base_link,0.14,0.2,0.3,0.0,0.0,0.198669330795061,0.980066577841242
CSV
cat >ros-same.csv <<'CSV'
t,px,py,pz,qx,qy,qz,qw
1702000000.123456789,0.1,0.2,0.3,0.0,0.0,0.0,1.0
1702000000.133456789,0.11,0.2,0.3,0.0,0.0,0.0499791692706783,0.998750260394966
1702000000.143456789,0.12,0.2,0.3,0.0,0.0,0.0998334166468282,0.995004165278026
1702000000.153456789,0.13,0.2,0.3,0.0,0.0,0.149438132473599,0.988771077936042
1702000000.163456789,0.14,0.2,0.3,0.0,0.0,0.198669330795061,0.980066577841242
CSV
expect_status 2 quat-diff ros1.csv ros-same.csv
expect_err_match "^quat-diff: error: ros1\.csv:1: unknown column '%time'; .*--columns"
expect_status 0 quat-diff --columns ros-pose --absolute-time --json ros1.csv ros-same.csv \
  --tolerance-rad 0 --tolerance-m 0
grep -q '"interpolated": false' last.out || fail "the ROS 1 stamps are not the seconds they stand for"
expect_status 2 quat-diff --columns ros-pose --time-unit ns ros1.csv ros-same.csv
expect_err_match "^quat-diff: error: --time-unit does not apply to ros1\.csv:1: its time columns"

# ROS 2: ros2 topic echo --csv writes no header; the stamp in seconds and nanoseconds, the frame
# id (here empty), position, orientation x y z w.
cat >ros2.csv <<'CSV'
1702000000,123456789,,0.1,0.2,0.3,0.0,0.0,0.0,1.0
1702000000,133456789,,0.11,0.2,0.3,0.0,0.0,0.0499791692706783,0.998750260394966
1702000000,143456789,,0.12,0.2,0.3,0.0,0.0,0.0998334166468282,0.995004165278026
1702000000,153456789,,0.13,0.2,0.3,0.0,0.0,0.149438132473599,0.988771077936042
1702000000,163456789,,0.14,0.2,0.3,0.0,0.0,0.198669330795061,0.980066577841242
CSV
expect_status 0 quat-diff --columns ros-pose --absolute-time --json ros2.csv ros-same.csv \
  --tolerance-rad 0 --tolerance-m 0
grep -q '"interpolated": false' last.out || fail "the ROS 2 stamps are not the seconds they stand for"
expect_status 0 quat-diff --columns ros-pose --absolute-time --json ros1.csv ros2.csv \
  --tolerance-rad 0 --tolerance-m 0
grep -q '"interpolated": false' last.out || fail "ROS 1 and ROS 2 stamps differ"
# A nanosecond field out of [0, 1e9) is refused, naming the line.
sed '2s/,133456789,/,1133456789,/' ros2.csv >ros2-bad.csv
expect_status 2 quat-diff --columns ros-pose ros2-bad.csv ros-same.csv
expect_err_match "^quat-diff: error: ros2-bad\.csv:2: column header\.stamp\.nanosec: '1133456789' is not an integer in \[0, 999999999\]"
# Without the preset a header-less file is still an error.
expect_status 2 quat-diff ros2.csv ros-same.csv
expect_err_match "^quat-diff: error: ros2\.csv:1: unknown column '1702000000'"
# bagpy (ROS 1 bags to CSV): Time (the receipt, in seconds) first, the message's fields by their
# dotted paths, the stamp in header.stamp.secs and header.stamp.nsecs.
cat >bagpy.csv <<'CSV'
Time,header.seq,header.stamp.secs,header.stamp.nsecs,header.frame_id,pose.position.x,pose.position.y,pose.position.z,pose.orientation.x,pose.orientation.y,pose.orientation.z,pose.orientation.w
1702000000.2,0,1702000000,123456789,base_link,0.1,0.2,0.3,0.0,0.0,0.0,1.0
1702000000.21,1,1702000000,133456789,base_link,0.11,0.2,0.3,0.0,0.0,0.0499791692706783,0.998750260394966
1702000000.22,2,1702000000,143456789,base_link,0.12,0.2,0.3,0.0,0.0,0.0998334166468282,0.995004165278026
1702000000.23,3,1702000000,153456789,base_link,0.13,0.2,0.3,0.0,0.0,0.149438132473599,0.988771077936042
1702000000.24,4,1702000000,163456789,base_link,0.14,0.2,0.3,0.0,0.0,0.198669330795061,0.980066577841242
CSV
expect_status 0 quat-diff --columns ros-pose --absolute-time --json bagpy.csv ros-same.csv \
  --tolerance-rad 0 --tolerance-m 0
grep -q '"interpolated": false' last.out || fail "bagpy's stamps are not the seconds they stand for"
# geometry_msgs/TransformStamped (vicon_bridge): ros-transform, as rostopic, bagpy and ros2 write
# it; the pose is the translation and the rotation, the child frame is skipped.
sed -e '1s/field\.pose\.position\./field.transform.translation./g' \
    -e '1s/field\.pose\.orientation\./field.transform.rotation./g' \
    -e '1s/field\.header\.frame_id,/field.header.frame_id,field.child_frame_id,/' \
    -e '2,$s/,base_link,/,base_link,marker,/' ros1.csv >tf1.csv
sed -e '1s/pose\.position\./transform.translation./g' -e '1s/pose\.orientation\./transform.rotation./g' \
    -e '1s/header\.frame_id,/header.frame_id,child_frame_id,/' \
    -e '2,$s/,base_link,/,base_link,marker,/' bagpy.csv >tf-bagpy.csv
sed 's/^\([0-9]*,[0-9]*,\),/\1world,marker,/' ros2.csv >tf2.csv
for f in tf1.csv tf-bagpy.csv tf2.csv; do
  expect_status 0 quat-diff --columns ros-transform --absolute-time --json "$f" ros-same.csv \
    --tolerance-rad 0 --tolerance-m 0
  grep -q '"interpolated": false' last.out || fail "$f: TransformStamped stamps are misread"
done
grep -q 'world,marker' tf2.csv && grep -q 'field.child_frame_id' tf1.csv ||
  fail "the TransformStamped files were not made"
echo "columns: ok"
