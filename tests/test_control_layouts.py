"""Named parameter layouts: one declaration gives the indices, the vector and the docs table."""

import importlib
import re
from pathlib import Path

import numpy as np
import pytest

import deltarobot.control as ctl
from deltarobot._layout import Entry, Layout, block
from deltarobot.control import _kernels as K
from deltarobot.dynamics import _kernels as DK
from deltarobot.dynamics import actuators as A
from deltarobot.dynamics import friction as F

ROOT = Path(__file__).resolve().parents[1]
MARKED = re.compile(r"<!-- layout: ([\w.]+) [^\n]*-->\n(.*?)<!-- end layout -->", re.S)

RUN = Layout(  # the shape of the compiled loop's run settings: scalars, then a block
    "run settings",
    f"""
    payload_mass                    | kg | payload mass
    seed                            | –  | noise seed
    friction[{F.N_FRICTION_PARAMS}] | –  | plant friction, layout FRICTION
    """,
)


def test_offsets_follow_the_declared_order_and_sizes():
    assert RUN.indices("payload_mass", "seed", "friction") == (0, 1, 2)
    assert RUN.size == 2 + F.N_FRICTION_PARAMS
    assert RUN.slice("friction") == slice(2, 2 + F.N_FRICTION_PARAMS)
    assert RUN.names == ("payload_mass", "seed", "friction")
    assert isinstance(RUN.entries[0], Entry) and RUN.entries[2].size == F.N_FRICTION_PARAMS


def test_table_text_equals_the_entry_list():
    listed = Layout(
        "run settings",
        [
            ("payload_mass", "kg", "payload mass"),
            ("seed", "", "noise seed"),
            block("friction", F.N_FRICTION_PARAMS, "", "plant friction, layout FRICTION"),
        ],
    )
    assert listed.entries == RUN.entries
    # a meaning may hold "|"; "-" is no unit as "–" is
    (e,) = Layout("x", "a[2] | - | one | two").entries
    assert (e.name, e.unit, e.meaning, e.size) == ("a", "", "one | two", 2)


def test_table_text_errors_name_the_line():
    with pytest.raises(ValueError, match=r"x: 'a \| kg' should have 3 cells split by \|"):
        Layout("x", "a | kg")
    with pytest.raises(ValueError, match=r"x: 'a\[n\]' is not a name or name\[size\]"):
        Layout("x", "a[n] | kg | mass")
    with pytest.raises(ValueError, match=r"entry 'a' must have size >= 1"):
        Layout("x", "a[0] | kg | mass")


def test_vector_fill_and_unpack_round_trip():
    fr = np.arange(F.N_FRICTION_PARAMS, dtype=float)
    v = RUN.vector(payload_mass=0.5, seed=3, friction=fr)
    np.testing.assert_array_equal(v, [0.5, 3.0, *fr])
    assert RUN.unpack(v) == {"payload_mass": 0.5, "seed": 3.0, "friction": tuple(fr)}
    part = RUN.fill(RUN.zeros(), seed=7)
    np.testing.assert_array_equal(part, [0.0, 7.0] + [0.0] * F.N_FRICTION_PARAMS)
    np.testing.assert_array_equal(RUN.fill(RUN.zeros(), friction=2.0)[2:], 2.0)  # broadcast


def test_layout_errors_name_the_entry():
    with pytest.raises(ValueError, match=r"run settings vector: missing seed"):
        RUN.vector(payload_mass=0.5, friction=0.0)
    with pytest.raises(ValueError, match=r"run settings has no entry 'mass'; entries: payload"):
        RUN.fill(RUN.zeros(), mass=1.0)
    with pytest.raises(ValueError, match=r"run settings\.friction takes 1 or 8 values"):
        RUN.fill(RUN.zeros(), friction=[1.0, 2.0])
    with pytest.raises(ValueError, match=r"run settings\.seed takes one value"):
        RUN.fill(RUN.zeros(), seed=[1.0, 2.0])
    with pytest.raises(ValueError, match=r"must have shape \(10,\)"):
        RUN.fill(np.zeros(3), seed=1.0)
    with pytest.raises(ValueError, match=r"entry 'a' is declared twice"):
        Layout("x", [("a", "", ""), ("a", "", "")])
    with pytest.raises(ValueError, match=r"entry 'a' must have size >= 1"):
        Layout("x", [block("a", 0, "", "")])


@pytest.mark.parametrize(
    ("layout", "constants"),
    [
        (K.PD, {"kp": K.PD_KP, "kd": K.PD_KD}),
        (K.CSMC, {"lam": K.CS_LAM, "k_pd": K.CS_KPD, "k_s": K.CS_KS, "sw": K.CS_SW}),
        (K.NFTSM, {"alpha": K.NF_ALPHA, "eta": K.NF_ETA, "x2": K.NF_X2, "sw2_param": K.NF_SWP2}),
        (DK.MODEL, {"i_joint": DK.P_I_JOINT, "k_bb": DK.P_K_BB, "g": DK.P_G}),
        (F.FRICTION, {"viscous": F.F_VISCOUS, "ripple_phase": F.F_RIPPLE_PHASE}),
        (A.MOTOR, {"resistance": A.M_RESISTANCE, "mode": A.M_MODE}),
    ],
)
def test_kernel_constants_are_the_layout_offsets(layout, constants):
    for name, index in constants.items():
        assert type(index) is int and index == layout.offset(name)


def test_kernel_layout_sizes_are_unchanged():
    # the compiled loop and stored run folders rely on these lengths
    assert (K.PD_N, K.CS_N, K.NF_N) == (6, 11, 13)
    assert (DK.N_PARAMS, F.N_FRICTION_PARAMS, A.N_MOTOR_PARAMS) == (8, 8, 6)


def test_gain_vectors_read_back_by_name():
    g = ctl.RNFTSMC_DEFAULT
    nf = K.NFTSM.unpack(g.vector())
    assert (nf["k"], nf["eta"], nf["x0"], nf["sw"], nf["sw_param"]) == (g.k, g.eta, g.b0, 2.0, 1e-3)
    cs = K.CSMC.unpack(ctl.CSMC_THESIS.vector())
    assert cs["lam"] == (4.0, 4.0, 4.0) and cs["k_s"] == ctl.CSMC_THESIS.k_s
    assert K.PD.unpack(ctl.PD_DEFAULT.vector()) == {"kp": (100.0,) * 3, "kd": (6.0,) * 3}


def _marked_tables() -> list[tuple[str, str, str]]:
    found = []
    for page in sorted((ROOT / "docs").glob("*.md")):
        for path, table in MARKED.findall(page.read_text()):
            found.append((page.name, path, table))
    return found


def test_docs_carry_every_kernel_layout():
    paths = {path for _, path, _ in _marked_tables()}
    assert paths >= {
        "deltarobot.control._kernels.PD",
        "deltarobot.control._kernels.CSMC",
        "deltarobot.control._kernels.NFTSM",
        "deltarobot.control._kernels.TV_NFTSM",
        "deltarobot.control._robust_kernels.DOB_CSMC",
        "deltarobot.control._robust_kernels.DOB_NFTSM",
        "deltarobot.control._robust_kernels.TDE_NFTSM",
        "deltarobot.control._robust_kernels.STA",
        "deltarobot.dynamics._kernels.MODEL",
        "deltarobot.dynamics.friction.FRICTION",
        "deltarobot.dynamics.actuators.MOTOR",
    }


@pytest.mark.parametrize(("page", "path", "table"), _marked_tables())
def test_docs_tables_equal_the_layouts(page, path, table):
    module, name = path.rsplit(".", 1)
    layout = getattr(importlib.import_module(module), name)
    assert table == layout.table(), f"docs/{page}: replace the {path} table with\n{layout.table()}"
