"""Animation of a run directory: run-file contract, drawn geometry, videos and snapshots."""

from __future__ import annotations

import dataclasses
import json
import math
import sys

import numpy as np
import pytest

import deltarobot as dr
from deltarobot import _kinematics_kernels as K
from deltarobot.cli import main
from deltarobot.errors import MissingExtraError, ScenarioError
from deltarobot.report import animation as A
from deltarobot.report.frame_timing import frame_times
from deltarobot.report.skeleton import skeleton

imageio = pytest.importorskip("imageio.v3")

COLUMNS = "t,q1,q2,q3,q1_ref,q2_ref,q3_ref,x,y,z,x_ref,y_ref,z_ref".split(",")
DURATION = 0.5  # s
DPI = 50  # small frames keep the tests fast


def circle(t):
    """The thesis circle: radius 0.254 m (10 in) at z = -0.762 m (-30 in), 0.5 rev/s."""
    return np.stack(
        [0.254 * np.cos(np.pi * t), 0.254 * np.sin(np.pi * t), np.full_like(t, -0.762)], axis=1
    )


def write_run(path, robot=None, columns=COLUMNS, torque_limit=None, dt=0.01):
    """A synthetic run directory: the reference is the circle, the "actual" path lags it."""
    robot = robot or dr.presets.thesis()
    path.mkdir(parents=True, exist_ok=True)
    t = np.arange(0.0, DURATION + dt / 2, dt)
    p_ref = circle(t)
    p = circle(t - 0.05)  # a visible tracking lag
    data = {"t": t}
    for name, arr in (
        ("q", dr.inverse_kinematics(robot, p)),
        ("q_ref", dr.inverse_kinematics(robot, p_ref)),
    ):
        for i in range(3):
            data[f"q{i + 1}{name[1:]}"] = arr[:, i]
    for k, axis in enumerate("xyz"):
        data[axis] = p[:, k]
        data[f"{axis}_ref"] = p_ref[:, k]
    table = np.column_stack([data[c] for c in columns])
    np.savetxt(path / "timeseries.csv", table, delimiter=",", header=",".join(columns), comments="")
    fields = dataclasses.asdict(robot)
    fields["torque_limit"] = torque_limit  # JSON has no inf: null or "inf"
    (path / "robot.json").write_text(json.dumps(fields))
    return path


@pytest.fixture(scope="module")
def run_dir(tmp_path_factory):
    return write_run(tmp_path_factory.mktemp("run") / "circle")


def is_red(frame):
    """Pixels near tab:red (214, 39, 40), the actual path."""
    r, g, b = (frame[..., k].astype(int) for k in range(3))
    return (r > 150) & (g < 110) & (b < 110)


# --- run directory ----------------------------------------------------------------------


@pytest.mark.parametrize("limit", [None, "inf", "Infinity"])
def test_load_run_rebuilds_robot_and_series(tmp_path, limit):
    robot = dr.presets.thesis()
    run = A.load_run_data(write_run(tmp_path / "r", robot, torque_limit=limit))
    assert run.robot == robot  # torque_limit back to inf, every other field equal
    t = np.arange(0.0, DURATION + 0.005, 0.01)
    np.testing.assert_allclose(run.t, t, rtol=0, atol=1e-15)
    np.testing.assert_allclose(run.p_ref, circle(t), atol=1e-15)
    np.testing.assert_allclose(dr.forward_kinematics(robot, run.q), run.p, atol=1e-12)


def test_missing_column_is_named(tmp_path):
    cols = [c for c in COLUMNS if c != "z_ref"]
    with pytest.raises(ScenarioError, match=r"missing column\(s\) z_ref"):
        A.load_run_data(write_run(tmp_path / "r", columns=cols))


def test_missing_files_are_named(tmp_path):
    d = write_run(tmp_path / "r")
    (d / "robot.json").unlink()
    with pytest.raises(ScenarioError, match=r"missing file robot\.json"):
        A.load_run_data(d)
    (d / "timeseries.csv").unlink()
    with pytest.raises(ScenarioError, match=r"missing file timeseries\.csv"):
        A.load_run_data(d)


def test_cli_exit_2_names_the_column(tmp_path, capsys):
    d = write_run(tmp_path / "r", columns=[c for c in COLUMNS if c != "q2"])
    assert main(["animate", str(d), "--format", "gif"]) == 2
    err = capsys.readouterr().err
    assert "deltarobot animate: error" in err and "q2" in err
    assert not (d / "animation.gif").exists()


def test_non_finite_tail_is_cut_with_a_warning(tmp_path):
    d = write_run(tmp_path / "r")
    lines = (d / "timeseries.csv").read_text().splitlines()
    lines[30] = ",".join(["nan"] * len(COLUMNS))  # data row 30 diverged
    (d / "timeseries.csv").write_text("\n".join(lines) + "\n")
    with pytest.warns(UserWarning, match="non-finite"):
        run = A.load_run_data(d)
    assert run.t.size == 29


# --- geometry ---------------------------------------------------------------------------


def test_skeleton_lengths_and_layout():
    robot = dr.presets.thesis()
    t = np.linspace(0.0, 2.0, 41)
    p = circle(t)
    q = dr.inverse_kinematics(robot, p)
    sk = skeleton(robot, q, p)
    n = t.size
    # elbows: rf from the joints, and where the compiled kernel puts them
    arm = np.linalg.norm(sk.elbows - sk.joints, axis=-1)
    np.testing.assert_allclose(arm, robot.rf, rtol=0, atol=1e-9)
    for k in range(n):
        ref = np.empty((3, 3))
        K.elbows(robot.geometry(), q[k], ref)
        np.testing.assert_allclose(sk.elbows[k], ref, atol=1e-12)
    # every rod is re long: the drawing closes the loops of the inverse kinematics
    rods = sk.rods[..., 1, :] - sk.rods[..., 0, :]
    np.testing.assert_allclose(np.linalg.norm(rods, axis=-1), robot.re, rtol=0, atol=1e-9)
    # the two rods of a leg are parallel and rod_spacing apart along the hinge axis
    np.testing.assert_allclose(rods[..., 0, :], rods[..., 1, :], atol=1e-12)
    gap = sk.rods[..., 1, 0, :] - sk.rods[..., 0, 0, :]
    hinge = np.stack([K.COS_PHI, K.SIN_PHI, np.zeros(3)], axis=1)
    np.testing.assert_allclose(
        gap, robot.rod_spacing * np.broadcast_to(hinge, gap.shape), atol=1e-12
    )
    # triangles: sides f and e, the joints and attachments at their midpoints
    for tri, side, mids in ((sk.base, robot.f, sk.joints), (sk.platform, robot.e, sk.attachments)):
        edges = np.diff(tri, axis=-2)
        np.testing.assert_allclose(np.linalg.norm(edges, axis=-1), side, atol=1e-12)
        # edge k runs from vertex k to k + 1; the side through leg k's point is edge k - 1
        midpoints = tri[..., :3, :] + edges / 2
        np.testing.assert_allclose(np.roll(midpoints, 1, axis=-2), mids, atol=1e-12)
    np.testing.assert_allclose(sk.platform[..., :3, :].mean(axis=-2), p, atol=1e-12)
    assert np.all(sk.base[:, 2] == 0.0)
    # leg 1 lies in the YZ plane on the -y side
    assert abs(sk.joints[0, 0]) < 1e-15 and sk.joints[0, 1] < 0
    # the polylines drawn hold exactly these points, with NaN breaks between legs
    arms = sk.arm_polyline()
    assert arms.shape == (n, 8, 3) and np.isnan(arms[:, [2, 5]]).all()
    np.testing.assert_array_equal(arms[:, 1], sk.elbows[:, 0])
    fore = sk.forearm_polyline()
    assert fore.shape == (n, 17, 3) and np.isnan(fore[:, [5, 11]]).all()


def test_skeleton_defaults_to_forward_kinematics():
    robot = dr.presets.clavel1991()
    q = np.array([0.3, 0.5, 0.7])
    sk = skeleton(robot, q)
    rods = np.linalg.norm(sk.rods[..., 1, :] - sk.rods[..., 0, :], axis=-1)
    np.testing.assert_allclose(rods, robot.re, atol=1e-9)


# --- frames and files -------------------------------------------------------------------


@pytest.mark.parametrize(("fps", "speed"), [(25, 1.0), (10, 0.5), (7, 3.0)])
def test_frame_times(fps, speed):
    t = np.linspace(0.0, 2.0, 2001)
    times = frame_times(t, fps, speed)
    assert times.size == math.floor(2.0 * fps / speed + 1e-9) + 1
    np.testing.assert_allclose(np.diff(times), speed / fps)
    assert times[0] == 0.0 and times[-1] <= 2.0 + 1e-12


@pytest.mark.parametrize(("views", "size"), [(1, (768, 800)), (2, (1280, 672)), (4, (1024, 960))])
def test_render_views(run_dir, views, size):
    run = A.load_run_data(run_dir)
    frames = list(A.render_frames(run.robot, run.t, run.q, run.p, run.p_ref, views=views, fps=4))
    assert len(frames) == 3  # 0, 0.25, 0.5 s
    assert frames[0].shape == (size[1], size[0], 3) and frames[0].dtype == np.uint8
    # the actual path grows; the desired path and the robot make the frames differ
    red = [int(is_red(f).sum()) for f in frames]
    assert red[0] > 0 and red[2] > red[1] > red[0]
    assert np.mean(frames[0] != frames[-1]) > 0.001
    if views == 4:  # every view shows the path
        h, w = frames[-1].shape[0] // 2, frames[-1].shape[1] // 2
        quads = [
            is_red(frames[-1][i * h : (i + 1) * h, j * w : (j + 1) * w])
            for i in (0, 1)
            for j in (0, 1)
        ]
        assert all(q.sum() > 50 for q in quads)


def test_blitted_frame_matches_a_full_draw(run_dir, tmp_path):
    run = A.load_run_data(run_dir)
    *_, last = A.render_frames(run.robot, run.t, run.q, run.p, run.p_ref, fps=2, dpi=DPI)
    png = A.snapshot(run_dir, float(run.t[-1]), tmp_path / "end.png", dpi=DPI)
    full = imageio.imread(png)[..., :3]
    assert full.shape == last.shape
    # the same picture; only the 3-D view's depth sorting may change a few pixels
    assert np.mean(np.any(full != last, axis=-1)) < 1e-4


def test_gif(run_dir, tmp_path):
    fps = 10
    out = A.animate_run(run_dir, tmp_path / "a.gif", views=4, fps=fps, dpi=DPI, progress=False)
    frames = imageio.imread(out, index=None)
    assert abs(frames.shape[0] - fps * DURATION) <= 1
    assert 200 < frames.shape[2] < 4000 and 200 < frames.shape[1] < 4000
    assert not all(np.array_equal(frames[0], f) for f in frames[1:])
    assert imageio.immeta(out, index=0)["duration"] == 1000 / fps
    assert is_red(frames[-1]).sum() > is_red(frames[0]).sum()


def test_mp4(run_dir, tmp_path):
    pytest.importorskip("imageio_ffmpeg")
    import imageio.v2 as iio2

    fps, speed = 10, 0.5
    out = A.animate_run(
        run_dir, tmp_path / "a.mp4", views=1, fps=fps, speed=speed, dpi=DPI, progress=False
    )
    reader = iio2.get_reader(out, format="FFMPEG")
    frames = [np.asarray(f) for f in reader]
    meta = reader.get_meta_data()
    reader.close()
    assert abs(len(frames) - fps * DURATION / speed) <= 1
    assert meta["fps"] == fps and meta["codec"] == "h264"
    h, w, _ = frames[0].shape
    assert 200 < w < 4000 and 200 < h < 4000 and w % 16 == 0 and h % 16 == 0
    assert np.mean(np.abs(frames[0].astype(int) - frames[-1]) > 40) > 0.001


@pytest.mark.parametrize("fmt", ["mp4", "gif"])
def test_video_without_the_extra(run_dir, tmp_path, monkeypatch, fmt):
    for name in ("imageio", "imageio.v2", "imageio_ffmpeg"):
        monkeypatch.setitem(sys.modules, name, None)  # import raises ImportError
    with pytest.raises(MissingExtraError, match=rf"writing {fmt} needs .*deltarobot\[video\]"):
        A.animate_run(run_dir, tmp_path / f"a.{fmt}", fps=2, dpi=DPI, progress=False)
    assert not (tmp_path / f"a.{fmt}").exists()


def test_snapshot_and_bad_arguments(run_dir, tmp_path):
    out = A.snapshot(run_dir, 0.25, tmp_path / "s.png", views=2, dpi=DPI)
    img = imageio.imread(out)
    assert img.shape[:2] == (336, 640)
    assert is_red(img[..., :3]).sum() > 0
    with pytest.raises(ScenarioError, match="time must lie in the run"):
        A.snapshot(run_dir, 0.6, tmp_path / "s.png")
    with pytest.raises(ScenarioError, match="views"):
        A.animate_run(run_dir, tmp_path / "a.gif", views=3)
    with pytest.raises(ScenarioError, match="fps"):
        A.animate_run(run_dir, tmp_path / "a.gif", fps=0)
    with pytest.raises(ScenarioError, match=r"does not end in \.mp4"):
        A.animate_run(run_dir, tmp_path / "a.gif", fmt="mp4")


def test_cli_snapshot(run_dir, tmp_path, capsys):
    out = tmp_path / "snap.png"
    assert (
        main(
            [
                "animate",
                str(run_dir),
                "--snapshot",
                "0.3",
                "--views",
                "1",
                "--dpi",
                "40",
                "--out",
                str(out),
            ]
        )
        == 0
    )
    assert capsys.readouterr().out.strip() == str(out)
    assert imageio.imread(out).shape[:2] == (320, 304)
