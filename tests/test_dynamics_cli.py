"""``deltarobot torques``: files written, numbers equal to the models' inverse dynamics."""

from __future__ import annotations

import numpy as np

import deltarobot as dr
from deltarobot.cli import main
from deltarobot.dynamics import LumpedModel, RigidModel


def test_torques_command_writes_csv_and_png(tmp_path, capsys):
    assert main(["torques", "--out", str(tmp_path), "--samples", "41"]) == 0
    assert "peak |tau|" in capsys.readouterr().out
    png = tmp_path / "torques.png"
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    table = np.genfromtxt(tmp_path / "torques.csv", delimiter=",", names=True)
    assert len(table) == 41
    t = table["t_s"]
    np.testing.assert_allclose(t, np.linspace(0.0, 2.0, 41))
    # rebuild the reference from the circle's closed form: x = R cos πt, y = R sin πt
    robot = dr.presets.thesis()
    w, r = np.pi, 0.254
    p = np.stack([r * np.cos(w * t), r * np.sin(w * t), np.full_like(t, -0.762)], axis=-1)
    v = np.stack([-r * w * np.sin(w * t), r * w * np.cos(w * t), 0 * t], axis=-1)
    a = np.stack([-r * w * w * np.cos(w * t), -r * w * w * np.sin(w * t), 0 * t], axis=-1)
    q = dr.inverse_kinematics(robot, p)
    jac = dr.jacobian(robot, q)
    qd = np.linalg.solve(jac, v[..., None])[..., 0]
    qdd = np.linalg.solve(
        jac, (a - np.einsum("nij,nj->ni", dr.jacobian_dot(robot, q, qd), qd))[..., None]
    )[..., 0]
    np.testing.assert_allclose(
        np.column_stack([table[f"q{j}_rad"] for j in (1, 2, 3)]), q, atol=1e-12
    )
    for name, cls in (("lumped", LumpedModel), ("rigid", RigidModel)):
        tau = np.column_stack([table[f"tau{j}_{name}_Nm"] for j in (1, 2, 3)])
        np.testing.assert_allclose(
            tau, cls(robot).inverse_dynamics(q, qd, qdd), rtol=1e-9, atol=1e-12
        )


def test_torques_command_reports_an_unreachable_circle(tmp_path, capsys):
    assert main(["torques", "--preset", "clavel1991", "--out", str(tmp_path)]) == 2
    assert "deltarobot torques: error:" in capsys.readouterr().err
