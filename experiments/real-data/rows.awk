# The leave-one-out reports (lwr-generalize --leave-one-out --loo-timed
# --loo-shape) -> results.csv: one row per left-out demo and configuration, the RMS errors in
# degrees and millimetres of the generalization and of the three baselines, timed and shape only;
# then those of the reference of timing alone (own_path: the left-out demo's own recording re-timed
# to the kernel-weighted mean duration of the others), and its largest orientation
# error, timed and shape only.
BEGIN {
  OFS = ","
  print "dataset", "config", "demo", "ok", "ori_deg", "pos_mm", "nearest_ori_deg", "nearest_pos_mm", \
    "kernel_mean_ori_deg", "kernel_mean_pos_mm", "mean_ori_deg", "mean_pos_mm", \
    "shape_ori_deg", "shape_pos_mm", "nearest_shape_ori_deg", "nearest_shape_pos_mm", \
    "kernel_mean_shape_ori_deg", "kernel_mean_shape_pos_mm", "mean_shape_ori_deg", "mean_shape_pos_mm", \
    "timed_max_ori_rad", "shape_max_ori_rad", \
    "own_path_ori_deg", "own_path_pos_mm", "own_path_shape_ori_deg", "own_path_shape_pos_mm", \
    "own_path_timed_max_ori_rad", "own_path_shape_max_ori_rad"
  deg = 45 / atan2(1, 1)
}
/^#/ { next }
FNR == 1 || $1 == "demo" {
  for (i = 1; i <= NF; i++) col[$i] = i
  n = split(FILENAME, part, "/"); config = part[n]; sub(/\.csv$/, "", config); dataset = part[n - 1]
  next
}
function o(name) { return $col[name "_rms_orientation_rad"] * deg }
function p(name) { return $col[name "_rms_position_m"] * 1000 }
{
  print dataset, config, $1, $col["ok"], o("timed"), p("timed"), o("nearest_timed"), p("nearest_timed"), \
    o("kernel_mean_timed"), p("kernel_mean_timed"), o("mean_timed"), p("mean_timed"), \
    o("shape"), p("shape"), o("nearest_shape"), p("nearest_shape"), \
    o("kernel_mean_shape"), p("kernel_mean_shape"), o("mean_shape"), p("mean_shape"), \
    $col["timed_max_orientation_rad"], $col["shape_max_orientation_rad"], \
    o("own_path_timed"), p("own_path_timed"), o("own_path_shape"), p("own_path_shape"), \
    $col["own_path_timed_max_orientation_rad"], $col["own_path_shape_max_orientation_rad"]
}
