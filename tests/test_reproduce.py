"""The reproduction report states each claim with a verdict."""

from deltarobot.report.reproduce import RUNS, reproduce


def test_reproduce_writes_every_claim(tmp_path):
    rep = reproduce(tmp_path, duration=2.5)
    text = (tmp_path / "reproduce.md").read_text()
    assert set(rep.results) == {label for label, *_ in RUNS}
    for claim in (
        "converged before 2 s",
        "joint RMS error 0.002 rad",
        "0.254 mm",
        "less chattering than CSMC",
    ):
        assert claim in text
    # the published gains are stated honestly: they miss the joint RMS claim in SI units
    published = rep.metrics["anftsmc-thesis (published gains)"]
    assert max(published.rms_joint_error_rad) > 0.002
    assert text.count("does not hold") >= 1
