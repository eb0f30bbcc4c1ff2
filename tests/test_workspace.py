"""Workspace sampling, conditioning and the largest usable cylinder.

The checks are independent of the search they test: condition numbers against
``numpy.linalg`` on the public Jacobian, reachability against inverse and forward
kinematics with the joint limits, the cylinder against a dense polar scan of the
usable set and a brute-force interval search, and the workspace's symmetry.
"""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from matplotlib.figure import Figure

import deltarobot as dr
from deltarobot import workspace as ws_mod
from deltarobot.cli import main
from deltarobot.report.workspace_figures import plot_workspace, workspace_samples, workspace_slices
from deltarobot.workspace import (
    DEFAULT_CONDITION_MAX,
    Cylinder,
    analyse_workspace,
    condition_map,
    largest_cylinder,
    sample_joint_space,
)

PRESETS = dr.presets.NAMES
FAST = dict(resolution=16, joint_samples=15, layers=24, angles=36, radial=24, slice_resolution=21)


@pytest.fixture(scope="module")
def thesis_ws():
    return analyse_workspace(dr.presets.thesis())


@pytest.fixture(scope="module", params=PRESETS)
def preset_ws(request):
    return analyse_workspace(dr.presets.get(request.param), **FAST)


def usable(robot, points, kmax=DEFAULT_CONDITION_MAX):
    reach, cond = condition_map(robot, points)
    with np.errstate(invalid="ignore"):
        return reach & (cond <= kmax)


# --- condition numbers ---------------------------------------------------------------------


def test_conditioning_kernel_matches_svd():
    rng = np.random.default_rng(0)
    mats = list(rng.normal(size=(200, 3, 3)))
    q, _ = np.linalg.qr(rng.normal(size=(3, 3)))
    mats.append(2.5 * q)  # isotropic: κ = 1
    u, _, vt = np.linalg.svd(rng.normal(size=(3, 3)))
    mats.append(u @ np.diag([3.0, 1.0, 1e-6]) @ vt)  # κ = 3e6
    mats.append(u @ np.diag([1.0, 1.0, 1.0 + 1e-9]) @ vt)
    for a in mats:
        cond, s_min = ws_mod._conditioning(np.ascontiguousarray(a))
        sv = np.linalg.svd(a, compute_uv=False)
        np.testing.assert_allclose(cond, sv[0] / sv[-1], rtol=1e-7)
        np.testing.assert_allclose(s_min, sv[-1], rtol=1e-7)
    singular = np.array([[1.0, 2.0, 3.0], [2.0, 4.0, 6.0], [0.0, 1.0, 1.0]])
    assert ws_mod._conditioning(singular)[0] == math.inf
    assert ws_mod._conditioning(np.zeros((3, 3)))[0] == math.inf


@pytest.mark.parametrize("name", PRESETS)
def test_condition_map_matches_the_public_jacobian(name):
    robot = dr.presets.get(name)
    rng = np.random.default_rng(1)
    home = robot.home_position()
    pts = home + rng.uniform(-0.7, 0.7, size=(300, 3)) * robot.re
    reach, cond = condition_map(robot, pts)
    assert reach.any() and not reach.all()
    for p, ok, k in zip(pts, reach, cond, strict=True):
        try:
            theta = dr.inverse_kinematics(robot, p)
            back = dr.forward_kinematics(robot, theta)
        except dr.UnreachableError:
            assert not ok and np.isnan(k)
            continue
        within = np.all((theta >= robot.theta_min) & (theta <= robot.theta_max))
        same = np.allclose(back, p, atol=1e-9)
        assert ok == (within and same)
        if ok:
            np.testing.assert_allclose(k, np.linalg.cond(dr.jacobian(robot, theta)), rtol=1e-8)
            np.testing.assert_allclose(
                k, dr.singularity_measures(robot, theta)["condition"], rtol=1e-8
            )
        else:
            assert np.isnan(k)


def test_condition_map_shapes_and_validation():
    robot = dr.presets.thesis()
    reach, cond = condition_map(robot, np.tile(robot.home_position(), (2, 5, 1)))
    assert reach.shape == cond.shape == (2, 5) and reach.all()
    with pytest.raises(ValueError, match="points"):
        condition_map(robot, np.zeros((4, 2)))
    with pytest.raises(ValueError, match="NaN or inf at index 1"):
        condition_map(robot, [[0, 0, -0.5], [0, np.nan, -0.5]])


def test_points_beyond_joint_limits_or_above_the_base_are_not_reachable():
    robot = dr.presets.thesis()
    above = np.array([0.0, 0.0, 0.3])  # the loops close only in another assembly mode
    with pytest.raises(dr.UnreachableError, match="not below the base plane"):
        dr.inverse_kinematics(robot, above)
    narrow = robot.replace(theta_min=-0.2, theta_max=0.2)
    home_theta = dr.inverse_kinematics(robot, robot.home_position())
    assert np.all(np.abs(home_theta) > 0.2)
    reach, _ = condition_map(robot, [above, robot.home_position()])
    assert reach.tolist() == [False, True]
    # with the joint limits opened up, the point is still excluded: wrong assembly mode
    wide = robot.replace(theta_min=-math.pi, theta_max=math.pi)
    assert condition_map(wide, [above, robot.home_position()])[0].tolist() == [False, True]
    assert not condition_map(narrow, robot.home_position())[0]


def rotate(points: np.ndarray, angle: float) -> np.ndarray:
    c, s = math.cos(angle), math.sin(angle)
    out = points.copy()
    out[..., 0] = c * points[..., 0] - s * points[..., 1]
    out[..., 1] = s * points[..., 0] + c * points[..., 1]
    return out


@settings(max_examples=40, deadline=None)
@given(u=st.tuples(*[st.floats(-1.0, 1.0)] * 3))
def test_conditioning_has_the_robots_threefold_and_mirror_symmetry(u):
    robot = dr.presets.autonox_rl5_1450()
    p = robot.home_position() + np.array(u) * np.array([0.8, 0.8, 0.5])
    images = np.stack([p, rotate(p, 2 * math.pi / 3), rotate(p, -2 * math.pi / 3), p * [-1, 1, 1]])
    reach, cond = condition_map(robot, images)
    # exactly on a boundary the images may round differently; elsewhere they agree
    if reach.all() or not reach.any():
        np.testing.assert_allclose(cond, cond[0], rtol=1e-8, equal_nan=True)


# --- joint-space sampling ------------------------------------------------------------------


@pytest.mark.parametrize("name", PRESETS)
def test_joint_samples_are_elbow_out_and_reachable(name):
    robot = dr.presets.get(name)
    theta, p, cond = sample_joint_space(robot, 9)
    assert theta.shape == p.shape and cond.shape == (len(p),) and len(p) > 100
    np.testing.assert_allclose(dr.forward_kinematics(robot, theta), p, atol=1e-12)
    # elbow-out: inverse kinematics returns the sampled angles
    np.testing.assert_allclose(dr.inverse_kinematics(robot, p), theta, atol=1e-7)
    inside = np.all((theta > robot.theta_min + 1e-9) & (theta < robot.theta_max - 1e-9), axis=1)
    reach, cond_p = condition_map(robot, p[inside])
    assert reach.all()
    np.testing.assert_allclose(cond_p, cond[inside], rtol=1e-8)
    # every kept pose is elbow-out: J_θ,ii > 0 for each leg
    _, jt = dr.thesis_jacobians(robot, theta)
    assert np.all(np.diagonal(jt, axis1=-2, axis2=-1) > 0)


# --- the analysis --------------------------------------------------------------------------


def test_summary_is_json_and_consistent(preset_ws):
    s = preset_ws.summary
    text = json.dumps(s, allow_nan=False)
    assert json.loads(text) == s
    assert 0 < s["usable_volume"] <= s["reachable_volume"]
    assert s["singularity_free_fraction"] == pytest.approx(
        s["usable_volume"] / s["reachable_volume"]
    )
    assert s["cylinder"]["volume"] <= s["usable_volume"] * 1.05
    c = s["condition"]
    assert 1.0 <= c["min"] <= c["median"] <= c["p90"] <= c["max"]
    assert s["z_range"][0] < s["cylinder"]["z_min"] < s["cylinder"]["z_max"] < s["z_range"][1]
    assert s["robot"] == preset_ws.robot.name and s["sampling"]["resolution"] == 16


def test_reachable_volume_agrees_with_monte_carlo(thesis_ws):
    ws = thesis_ws
    rng = np.random.default_rng(2)
    lo = np.array([ws.x[0], ws.y[0], ws.z[0]]) - 0.5 * np.array(
        [ws.x[1] - ws.x[0], ws.y[1] - ws.y[0], ws.z[1] - ws.z[0]]
    )
    hi = 2 * np.array([ws.x.mean(), ws.y.mean(), ws.z.mean()]) - lo
    pts = rng.uniform(lo, hi, size=(40000, 3))
    reach, cond = condition_map(ws.robot, pts)
    box = float(np.prod(hi - lo))
    mc_reach = reach.mean() * box
    mc_usable = (reach & (cond <= ws.condition_max)).mean() * box
    assert ws.summary["reachable_volume"] == pytest.approx(mc_reach, rel=0.04)
    assert ws.summary["usable_volume"] == pytest.approx(mc_usable, rel=0.04)


def test_arrays_are_read_only(thesis_ws):
    with pytest.raises(ValueError):
        thesis_ws.condition[0, 0, 0] = 1.0
    with pytest.raises(ValueError):
        thesis_ws.layer_radius[0] = 1.0


def test_cylinder_lies_inside_the_usable_set(thesis_ws):
    ws = thesis_ws
    cyl = ws.cylinder
    assert cyl.criterion == "max-volume" and cyl.radius > 0 and cyl.height > 0
    rng = np.random.default_rng(3)
    n = 30000
    r = 0.995 * cyl.radius * np.sqrt(rng.uniform(size=n))
    a = rng.uniform(0, 2 * math.pi, n)
    z = rng.uniform(cyl.z_min, cyl.z_max, n)
    inside = np.stack([r * np.cos(a), r * np.sin(a), z], axis=-1)
    assert cyl.contains(inside).all()
    assert usable(ws.robot, inside, ws.condition_max).all()


def test_cylinder_cannot_grow(thesis_ws):
    ws = thesis_ws
    cyl = ws.cylinder
    robot = ws.robot
    a = np.linspace(0, 2 * math.pi, 360, endpoint=False)

    def disc(radius, z):
        rr, aa = np.meshgrid(np.linspace(0, radius, 60), a, indexing="ij")
        return np.stack([rr * np.cos(aa), rr * np.sin(aa), np.full_like(rr, z)], axis=-1)

    # a 2 % wider cylinder over the same heights leaves the usable set somewhere
    wider = np.concatenate(
        [
            disc(1.02 * cyl.radius, z)
            for z in ws.layer_z
            if cyl.z_min - 1e-12 <= z <= cyl.z_max + 1e-12
        ]
    )
    assert not usable(robot, wider, ws.condition_max).all()
    # so does the same radius one layer further up or down (else the volume would grow)
    dz = ws.layer_z[1] - ws.layer_z[0]
    for z in (cyl.z_max + dz, cyl.z_min - dz):
        assert not usable(robot, disc(cyl.radius, z), ws.condition_max).all()


def independent_layer_radius(robot, z, r_max, kmax, n_r=300, n_a=90):
    """First non-usable radius on a dense polar grid, minimised over the angles."""
    rr, aa = np.meshgrid(
        np.linspace(0, r_max, n_r + 1),
        np.linspace(0, 2 * np.pi, n_a, endpoint=False),
        indexing="ij",
    )
    pts = np.stack([rr * np.cos(aa), rr * np.sin(aa), np.full_like(rr, z)], axis=-1)
    ok = usable(robot, pts, kmax)  # (n_r + 1, n_a)
    first_bad = np.where(ok.all(axis=0), n_r, np.argmin(ok, axis=0))
    return float(rr[np.maximum(first_bad.min() - 1, 0), 0]) if first_bad.min() > 0 else 0.0


@pytest.mark.parametrize("name", PRESETS)
def test_cylinder_search_matches_brute_force(name):
    robot = dr.presets.get(name)
    layers = 24
    cyl, layer_z, rho = ws_mod._analyse_cylinder(
        robot, DEFAULT_CONDITION_MAX, 0.0, None, layers, 72, 40
    )
    p = sample_joint_space(robot)[1]
    r_max = 1.1 * np.hypot(p[:, 0], p[:, 1]).max()
    step = r_max / 300
    ind = np.array(
        [independent_layer_radius(robot, z, r_max, DEFAULT_CONDITION_MAX) for z in layer_z]
    )
    # the polar grid brackets the boundary to within one radial step (and its angles differ)
    np.testing.assert_allclose(rho, ind, atol=1.5 * step + 0.01 * ind.max())
    best = 0.0
    for i in range(layers):
        for j in range(i + 1, layers):
            r = ind[i : j + 1].min()
            best = max(best, math.pi * r * r * (layer_z[j] - layer_z[i]))
    assert cyl.volume == pytest.approx(best, rel=0.05)
    assert cyl.volume >= best * 0.95
    assert largest_cylinder(robot, layers=layers) == cyl


def test_height_criterion_maximises_the_radius(thesis_ws):
    robot = thesis_ws.robot
    vol_cyl = thesis_ws.cylinder
    same = largest_cylinder(robot, height=vol_cyl.height)
    assert same.criterion == "max-radius"
    assert same.height == pytest.approx(vol_cyl.height)
    assert same.radius >= vol_cyl.radius - 1e-12
    short = largest_cylinder(robot, height=0.05)
    tall = largest_cylinder(robot, height=0.6)
    assert short.height == pytest.approx(0.05) and tall.height == pytest.approx(0.6)
    assert short.radius >= same.radius >= tall.radius > 0
    rng = np.random.default_rng(4)
    r = 0.995 * tall.radius * np.sqrt(rng.uniform(size=5000))
    a = rng.uniform(0, 2 * math.pi, 5000)
    z = rng.uniform(tall.z_min, tall.z_max, 5000)
    assert usable(robot, np.stack([r * np.cos(a), r * np.sin(a), z], axis=-1)).all()


def test_min_radius_and_impossible_requests():
    robot = dr.presets.clavel1991()
    free = largest_cylinder(robot, layers=30)
    wide = largest_cylinder(robot, layers=30, min_radius=1.05 * free.radius)
    assert wide.radius >= 1.05 * free.radius and wide.volume <= free.volume
    with pytest.raises(dr.UnreachableError, match="radius >= 10"):
        largest_cylinder(robot, min_radius=10.0, layers=10)
    with pytest.raises(dr.UnreachableError, match="height 5"):
        largest_cylinder(robot, height=5.0, layers=10)


def test_more_conditioning_slack_and_wider_joint_limits_never_shrink_the_workspace():
    robot = dr.presets.clavel1991()
    base = analyse_workspace(robot, **FAST)
    lax = analyse_workspace(robot, condition_max=8.0, **FAST)
    assert lax.summary["usable_volume"] >= base.summary["usable_volume"]
    assert lax.cylinder.volume >= base.cylinder.volume * (1 - 1e-6)
    assert lax.summary["reachable_volume"] == base.summary["reachable_volume"]
    narrow = robot.replace(theta_min=-0.6, theta_max=1.2)
    small = analyse_workspace(narrow, **FAST)
    # compare on the same points: the narrow robot reaches a subset
    pts = np.stack(np.meshgrid(base.x, base.y, base.z, indexing="ij"), axis=-1)
    reach_narrow, _ = condition_map(narrow, pts)
    assert np.all(base.reachable | ~reach_narrow)
    assert reach_narrow.sum() < base.reachable.sum()
    assert small.summary["reachable_volume"] < base.summary["reachable_volume"]


def test_thesis_circle_lies_in_the_usable_workspace(thesis_ws):
    # §5.8 / appendix C: radius 10 in, centred at (0, 0, -30 in)
    inch = dr.presets.INCH
    t = np.linspace(0, 2 * math.pi, 200)
    circle = np.stack(
        [10 * inch * np.cos(t), 10 * inch * np.sin(t), np.full_like(t, -30 * inch)], -1
    )
    assert usable(thesis_ws.robot, circle, thesis_ws.condition_max).all()
    k = np.argmin(np.abs(thesis_ws.layer_z + 30 * inch))
    assert thesis_ws.layer_radius[k] > 10 * inch


def test_parameters_are_validated():
    robot = dr.presets.thesis()
    for kwargs, field in [
        ({"condition_max": 1.0}, "condition_max"),
        ({"condition_max": math.inf}, "condition_max"),
        ({"min_radius": -0.1}, "min_radius"),
        ({"height": 0.0}, "height"),
        ({"resolution": 3}, "resolution"),
        ({"resolution": 10.5}, "resolution"),
        ({"layers": 1}, "layers"),
        ({"slice_resolution": 2}, "slice_resolution"),
    ]:
        with pytest.raises(ValueError, match=field):
            analyse_workspace(robot, **kwargs)
    with pytest.raises(ValueError, match="n must be"):
        sample_joint_space(robot, 1)


def test_cylinder_geometry():
    cyl = Cylinder(radius=0.2, z_min=-0.8, z_max=-0.5, criterion="max-volume")
    assert cyl.height == pytest.approx(0.3) and cyl.diameter == 0.4
    assert cyl.volume == pytest.approx(math.pi * 0.04 * 0.3)
    assert cyl.contains(
        [[0.1, 0.1, -0.6], [0.2, 0.0, -0.5], [0.15, 0.15, -0.6], [0, 0, -0.4]]
    ).tolist() == [True, True, False, False]
    d = cyl.as_dict()
    assert d["z_min"] == -0.8 and d["volume"] == pytest.approx(cyl.volume)


# --- figures and the command line ----------------------------------------------------------


def test_figures_are_written(tmp_path, preset_ws):
    paths = plot_workspace(preset_ws, tmp_path / "figs", dpi=40)
    assert [p.name for p in paths] == ["workspace_slices.png", "workspace_samples.png"]
    for p in paths:
        assert p.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and p.stat().st_size > 2000


def test_the_figures_are_figures_for_a_notebook(preset_ws):
    for build in (workspace_slices, workspace_samples):
        fig = build(preset_ws)
        assert isinstance(fig, Figure)
        assert [a.get_xlabel() for a in fig.axes[:2]] == ["x [mm]", "x [mm]"]


def test_cli_workspace_writes_summary_and_figures(tmp_path, capsys):
    out = tmp_path / "ws"
    rc = main(["workspace", "--preset", "clavel1991", "--out", str(out), "--resolution", "12"])
    assert rc == 0
    text = capsys.readouterr().out
    summary = json.loads((out / "workspace.json").read_text())
    assert summary["robot"] == "clavel1991" and summary["sampling"]["resolution"] == 12
    assert f"radius {summary['cylinder']['radius'] * 1e3:.1f} mm" in text
    assert (out / "workspace_slices.png").exists() and (out / "workspace_samples.png").exists()
    expected = largest_cylinder(dr.presets.clavel1991())
    assert summary["cylinder"]["radius"] == pytest.approx(expected.radius)


def test_cli_workspace_errors(tmp_path, capsys):
    rc = main(["workspace", "--out", str(tmp_path), "--min-radius", "5", "--resolution", "8"])
    assert rc == 2
    assert "workspace: error: no cylinder with radius >= 5.0 m" in capsys.readouterr().err
    with pytest.raises(SystemExit) as info:
        main(["workspace", "--out", str(tmp_path), "--condition-max", "0.5"])
    assert info.value.code == 2
