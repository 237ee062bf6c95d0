"""cdmp.Database's time alignment, GPR, start adaptation and spread limit against lwr-generalize.

The tool parses its options independently (CLI11, tools/lwr-generalize) into the same library
structs; for the same database file and options both must give the same DMP file, to the byte.
"""

import csv
import subprocess
import io
import json

import numpy as np
import pytest

import cdmp


@pytest.fixture(scope="module")
def valve(tool, tmp_path_factory):
    """The valve stand-in with its human variation (own durations, uneven speed, tremor, noise):
    the demos start at different poses and differ in timing, unlike the slerp family."""
    path = tmp_path_factory.mktemp("valve") / "valve.h5"
    tool("make-synthetic", "valve", "--angles=-45,-30,-15,0,15,30,45", "--rate", 100, "--seed", 7,
         "-o", path)
    return path


def start_pose(demos):
    """A start pose near the demos' but none of theirs: 2 cm and 0.1 rad away from demo 4's."""
    p = demos[4].p[0] + np.array([0.02, -0.01, 0.005])
    q = cdmp.qmul(cdmp.qexp([0.03, -0.02, 0.04]), demos[4].q[0])  # half-angle log, Eq. 10
    return p, q


def joined(values):
    return ",".join(repr(float(v)) for v in values)


def cases(demos):
    p, q = start_pose(demos)
    xyzw = np.roll(q, -1)
    return [
        # the combination: DTW, a Gaussian process and a start pose
        ({"align": "dtw"}, {"local_model": "gpr", "start_position": p, "start_orientation": q},
         ["--align", "dtw", "--local-model", "gpr", "--start-position", joined(p),
          "--start-orientation", joined(q)]),
        ({"align": "dtw", "align_scale": 0.03}, {"start_position": p, "start_fade": 0.4},
         ["--align", "dtw", "--align-scale", 0.03, "--start-position", joined(p), "--start-fade",
          0.4]),
        ({"position_scale": 2.0}, {"local_model": "gpr", "start_position": p / 2.0,
                                   "start_orientation": xyzw, "quat_order": "xyzw",
                                   "max_spread": 1.5},
         ["--position-scale", 2, "--local-model", "gpr", "--start-position", joined(p / 2.0),
          "--start-orientation", joined(xyzw), "--quat-order", "xyzw", "--max-spread", 1.5]),
    ]


@pytest.mark.parametrize("case", range(3))
def test_generalize_gives_lwr_generalize_bytes(tool, database, tmp_path, case):
    demos = cdmp.read(database)
    prepare, query, flags = cases(demos)[case]
    out = tmp_path / "new.json"
    tool("lwr-generalize", database, "--query", 40.5, "--no-provenance", "-q", "-o", out, *flags)
    mine = cdmp.Database(demos, **prepare).generalize(40.5, **query)
    theirs = cdmp.read_dmps(out)[0]
    for key in ("tau", "start_position", "goal_position", "start_orientation", "goal_orientation",
                "weights_p", "weights_o", "start_velocity", "start_omega_world"):
        np.testing.assert_allclose(getattr(mine, key), getattr(theirs, key), rtol=0, atol=1e-12,
                                   err_msg=key)
    assert mine.to_json() == out.read_text()  # and in fact to the last bit


def test_the_start_pose_is_reached_at_t0_and_the_goal_kept(database):
    demos = cdmp.read(database)
    p, q = start_pose(demos)
    db = cdmp.Database(demos, align="dtw")
    free = db.generalize(40.5, local_model="gpr")
    started = db.generalize(40.5, local_model="gpr", start_position=p, start_orientation=q)
    run = started.rollout(0.001)
    np.testing.assert_allclose(run.p[0], p, rtol=0, atol=1e-12)
    assert cdmp.distance(run.q[0], q) < 1e-12
    np.testing.assert_allclose(started.start_position, p, rtol=0, atol=1e-12)
    # the generalized start was elsewhere (so the start changed the result), its goal stays
    assert np.linalg.norm(free.start_position - p) > 0.01
    assert cdmp.distance(free.start_orientation, q) > 0.05
    np.testing.assert_allclose(started.goal_position, free.goal_position, rtol=0, atol=1e-12)
    assert cdmp.distance(started.goal_orientation, free.goal_orientation) < 1e-12
    # and the run ends there
    assert np.linalg.norm(run.p[-1] - free.goal_position) < 1e-3


def test_a_shorter_fade_reaches_the_generalized_path_sooner(database):
    demos = cdmp.read(database)
    p, _ = start_pose(demos)
    db = cdmp.Database(demos)
    free = db.generalize(40.5).rollout(0.001)
    gap = {}
    for fade in (1.0, 0.3):
        run = db.generalize(40.5, start_position=p, start_fade=fade).rollout(0.001)
        half = len(run.t) // 2
        gap[fade] = np.linalg.norm(run.p[half] - free.p[half])
    assert gap[0.3] < 0.2 * gap[1.0], gap


def test_the_goal_std_of_gpr_is_the_tools(tool, database, tmp_path):
    db = cdmp.Database(cdmp.read(database))
    out = tmp_path / "gpr.json"
    done = tool("lwr-generalize", database, "--query", 40.5, "--local-model", "gpr", "-o", out)
    settings = json.loads(out.read_text())["provenance"]["settings"]
    dmp, used = db.generalize(40.5, local_model="gpr", diagnostics=True)
    assert used["goal_std_position_m"] == settings["goal_std_position_m.query"]
    assert used["goal_std_orientation_rad"] == settings["goal_std_orientation_rad.query"]
    assert used["goal_std_position_m"] >= 0 and used["goal_std_orientation_rad"] > 0
    assert (f"goal predictive std {used['goal_std_position_m']:.3g} m, "
            f"{used['goal_std_orientation_rad']:.3g} rad") in done.stderr
    assert len(used["neighbours"]) == len(db) and used["coefficients"].shape == (len(db),)
    assert abs(used["coefficients"].sum() - 1.0) < 1e-9  # ordinary kriging's weights
    # the constant model has none; beyond the demos' queries (0 to 90) the std grows
    _, constant = db.generalize(40.5, diagnostics=True)
    assert constant["goal_std_position_m"] is None and constant["goal_std_orientation_rad"] is None
    _, far = db.generalize(110.0, local_model="gpr", diagnostics=True)
    assert far["goal_std_orientation_rad"] > 2 * used["goal_std_orientation_rad"]
    assert dmp.to_json() == db.generalize(40.5, local_model="gpr").to_json()


def read_report(path):
    return list(csv.DictReader(io.StringIO(path.read_text())))


LOO = [
    ({"align": "dtw"}, {"local_model": "gpr", "loo_start": "recorded", "loo_timed": True,
                        "loo_shape": True},
     ["--align", "dtw", "--local-model", "gpr", "--loo-start", "recorded", "--loo-timed",
      "--loo-shape"]),
    ({"align_scale": 0.05}, {"loo_shape": True, "start_fade": 0.5, "integrator": "rk4"},
     ["--align-scale", 0.05, "--loo-shape", "--start-fade", 0.5, "--integrator", "rk4"]),
]


@pytest.mark.parametrize("prepare,options,flags", LOO)
def test_leave_one_out_gives_the_report(tool, valve, tmp_path, prepare, options, flags):
    out = tmp_path / "loo.csv"
    tool("lwr-generalize", valve, "--leave-one-out", "-q", "-o", out, *flags)
    rows = read_report(out)
    mine = cdmp.Database(cdmp.read(valve), **prepare).leave_one_out(**options)
    assert len(mine) == len(rows) == 7
    for theirs, ours in zip(rows, mine):
        assert theirs["demo"] == ours["demo"] and (theirs["ok"] == "1") == ours["ok"]
        assert ours["ok"], ours["error"]
        numbers = [k for k in theirs if k not in ("demo", "s0", "ok", "nearest", "error")]
        assert set(numbers) | {"demo", "ok", "nearest", "error", "query"} == set(ours)
        for key in numbers:
            assert float(theirs[key]) == ours[key], key  # shortest round-trip digits: exact
    assert ("shape_rms_orientation_rad" in mine[0]) and (
        ("timed_rms_orientation_rad" in mine[0]) == options.get("loo_timed", False))


def mean_of(rows, key):
    return float(np.mean([r[key] for r in rows]))


def test_the_recorded_start_lowers_the_leave_one_out_error(valve):
    db = cdmp.Database(cdmp.read(valve))
    paper = db.leave_one_out(loo_timed=True, loo_start="generalized")
    started = db.leave_one_out(loo_timed=True)  # the default, as lwr-generalize's
    for key in ("timed_rms_position_m", "timed_rms_orientation_rad"):
        assert mean_of(started, key) < mean_of(paper, key), key
    # the baselines do not depend on the start
    assert [r["nearest_timed_rms_position_m"] for r in started] == \
        [r["nearest_timed_rms_position_m"] for r in paper]


def test_alignment_lowers_the_timed_leave_one_out_error(valve):
    none = cdmp.Database(cdmp.read(valve))
    dtw = cdmp.Database(cdmp.read(valve), align="dtw")
    assert none.align == "none" and none.reference is None
    assert dtw.align == "dtw" and dtw.reference in dtw.names
    assert dtw.generalize(10.0).to_json() != none.generalize(10.0).to_json()
    # averaged at aligned phase and re-timed by the generalized warp, the demos' uneven speeds
    # blur the prediction less (measured here: 0.126 against 0.132 rad, 15.3 against 16.2 mm)
    aligned = dtw.leave_one_out(loo_timed=True, loo_start="generalized")
    plain = none.leave_one_out(loo_timed=True, loo_start="generalized")
    for key in ("timed_rms_orientation_rad", "timed_rms_position_m"):
        assert mean_of(aligned, key) < mean_of(plain, key), key


def test_max_spread_refuses_what_the_tool_refuses(tool, bin_dir, database, tmp_path):
    db = cdmp.Database(cdmp.read(database))
    with pytest.raises(cdmp.DataError, match=r"more than the limit 0\.01"):
        db.generalize(40.5, max_spread=0.01)
    done = subprocess.run([str(bin_dir / "lwr-generalize"), str(database), "--query", "40.5",
                           "--max-spread", "0.01", "-o", str(tmp_path / "x.json")],
                          capture_output=True, text=True, check=False)
    assert done.returncode == 1 and "more than the limit 0.01" in done.stderr
    assert db.generalize(40.5, max_spread=np.pi).to_json() == db.generalize(40.5).to_json()


BAD = [
    ({"align": "warp"}, {}, "align 'warp' is not one of none, dtw"),
    ({"align_scale": 0.0}, {}, "DTW length scale must be a finite number > 0"),
    ({"align": "dtw", "align_scale": float("nan")}, {}, "DTW length scale"),
    ({}, {"local_model": "gp"}, "local_model 'gp' is not one of constant, linear, gpr"),
    ({}, {"start_fade": 0.0}, r"start fade must lie in \(0, 1\]"),
    ({}, {"start_fade": 1.5}, r"start fade must lie in \(0, 1\]"),
    ({}, {"start_position": [0.1, 0.2]}, r"start_position must have the shape \(3,\)"),
    ({}, {"start_position": [0.1, np.inf, 0.2]}, "start pose is not finite"),
    ({}, {"start_orientation": [1.0, 0.0, 0.0, 0.5]},
     r"start_orientation: the start orientation \(1,0,0,0.5\) is not a unit quaternion"),
    ({}, {"start_orientation": [1.0, 0.0, 0.0]}, r"start_orientation must have the shape \(4,\)"),
    ({}, {"start_orientation": [1.0, 0.0, 0.0, 0.0], "quat_order": "zyxw"},
     "quat_order 'zyxw' is not one of wxyz, xyzw"),
    ({}, {"max_spread": 4.0}, r"spread limit of the mean on S\^3 must lie in \[0, pi\]"),
    ({}, {"max_spread": -0.1}, r"must lie in \[0, pi\]"),
]


@pytest.mark.parametrize("prepare,query,message", BAD)
def test_bad_values_raise_value_errors(database, prepare, query, message):
    demos = cdmp.read(database)
    with pytest.raises(ValueError, match=message):
        cdmp.Database(demos, **prepare).generalize(40.5, **query)


@pytest.mark.parametrize("flags", [
    ["--align", "warp"], ["--align", "dtw", "--align-scale", 0], ["--local-model", "gp"],
    ["--start-fade", 0], ["--start-fade", 1.5], ["--start-position", "0.1,0.2"],
    ["--start-orientation", "1,0,0,0.5"], ["--max-spread", 4], ["--max-spread", -0.1],
])
def test_the_tool_refuses_the_same_values(bin_dir, database, tmp_path, flags):
    done = subprocess.run([str(bin_dir / "lwr-generalize"), str(database), "--query", "40.5",
                           "-o", str(tmp_path / "x.json"), *map(str, flags)],
                          capture_output=True, text=True, check=False)
    assert done.returncode == 2, done.stderr  # a usage error, as ValueError above
    assert not (tmp_path / "x.json").exists()


def test_bad_leave_one_out_values_raise_value_errors(database):
    db = cdmp.Database(cdmp.read(database))
    with pytest.raises(ValueError, match="loo_start 'own' is not one of generalized, recorded"):
        db.leave_one_out(loo_start="own")
    with pytest.raises(ValueError, match="integrator 'rk2' is not one of euler, rk4"):
        db.leave_one_out(integrator="rk2")
    with pytest.raises(ValueError, match=r"start fade must lie in \(0, 1\]"):
        db.leave_one_out(start_fade=-1.0, loo_start="recorded")
    with pytest.raises(ValueError, match="loo_start 'own'"):
        db.bandwidth("auto", loo_start="own")
