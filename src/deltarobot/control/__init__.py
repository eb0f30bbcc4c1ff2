"""Controllers for the Delta robot behind one protocol, with a compiled kernel.

Built-in controllers (:class:`CSMC`, :class:`RNFTSMC`, :class:`ANFTSMC`,
:class:`PDGravity`, :class:`ComputedTorque`, and beyond the thesis :class:`DOBCSMC`,
:class:`DOBANFTSMC`, :class:`TDENFTSMC`, :class:`SuperTwisting`, :class:`TVNFTSMC`)
take a frozen gains dataclass and run through :func:`deltarobot.control._law.control_law`;
:func:`get` builds one from a name in :data:`NAMES`. User controllers implement :class:`Controller`.
"""

from __future__ import annotations

from collections.abc import Callable

from .base import CompiledController, ControlInputs, Controller, ModelTerms, ReferenceSample
from .baselines import ComputedTorque, PDGravity
from .gain_sets import (
    ANFTSMC_DEFAULT,
    ANFTSMC_THESIS,
    COMPUTED_TORQUE_DEFAULT,
    CSMC_DEFAULT,
    CSMC_THESIS,
    KG_IN2_TO_KG_M2,
    PD_DEFAULT,
    RNFTSMC_DEFAULT,
)
from .gains import ANFTSMCGains, CSMCGains, PDGains, RNFTSMCGains
from .nftsmc import ANFTSMC, RNFTSMC, Adaptation
from .robust import DOBANFTSMC, DOBCSMC, TDENFTSMC, TVNFTSMC, SuperTwisting
from .robust_gains import (
    DOBANFTSMCGains,
    DOBCSMCGains,
    SuperTwistingGains,
    TDENFTSMCGains,
    TVNFTSMCGains,
)
from .smc import CSMC
from .switching import Switching, SwitchingKind

_FACTORIES: dict[str, Callable[[], CompiledController]] = {
    "csmc": lambda: CSMC(CSMC_DEFAULT),
    "csmc-thesis": lambda: CSMC(CSMC_THESIS),
    "rnftsmc": lambda: RNFTSMC(RNFTSMC_DEFAULT),
    "anftsmc": lambda: ANFTSMC(ANFTSMC_DEFAULT),
    "anftsmc-thesis": lambda: ANFTSMC(ANFTSMC_THESIS),
    "anftsmc-norm": lambda: ANFTSMC(ANFTSMC_THESIS, adaptation=Adaptation.NORM),
    "pd": lambda: PDGravity(PD_DEFAULT),
    "computed-torque": lambda: ComputedTorque(COMPUTED_TORQUE_DEFAULT),
    "dob-csmc": DOBCSMC,
    "dob-anftsmc": DOBANFTSMC,
    "tde-nftsmc": TDENFTSMC,
    "super-twisting": SuperTwisting,
    "tv-nftsmc": TVNFTSMC,
}

#: Names accepted by :func:`get`.
NAMES: tuple[str, ...] = tuple(_FACTORIES)


def get(name: str) -> CompiledController:
    """A built-in controller with a named gain set.

    ``csmc`` / ``anftsmc`` / ``rnftsmc``: default (tuning starting points);
    ``csmc-thesis``: Table 5.2 rescaled to SI; ``anftsmc-thesis``: §5.8 gains, per-joint
    adaptation; ``anftsmc-norm``: §5.8 gains with appendix E's norm adaptation;
    ``pd``, ``computed-torque``: baselines; ``dob-csmc``, ``dob-anftsmc``,
    ``tde-nftsmc``, ``super-twisting``, ``tv-nftsmc``: beyond the thesis, their tuned
    sets for a real drive. See docs/controllers.md.

    Parameters
    ----------
    name : str
        One of :data:`NAMES`.

    Returns
    -------
    CompiledController

    Raises
    ------
    ValueError
        ``name`` is not one of :data:`NAMES`.
    """
    try:
        factory = _FACTORIES[name]
    except (KeyError, TypeError):
        raise ValueError(f"unknown controller {name!r}; choose one of {', '.join(NAMES)}") from None
    return factory()


__all__ = [
    "ANFTSMC",
    "ANFTSMC_DEFAULT",
    "ANFTSMC_THESIS",
    "COMPUTED_TORQUE_DEFAULT",
    "CSMC",
    "CSMC_DEFAULT",
    "CSMC_THESIS",
    "DOBANFTSMC",
    "DOBCSMC",
    "KG_IN2_TO_KG_M2",
    "NAMES",
    "PD_DEFAULT",
    "RNFTSMC",
    "RNFTSMC_DEFAULT",
    "TDENFTSMC",
    "TVNFTSMC",
    "ANFTSMCGains",
    "Adaptation",
    "CSMCGains",
    "CompiledController",
    "ComputedTorque",
    "ControlInputs",
    "Controller",
    "DOBANFTSMCGains",
    "DOBCSMCGains",
    "ModelTerms",
    "PDGains",
    "PDGravity",
    "RNFTSMCGains",
    "ReferenceSample",
    "SuperTwisting",
    "SuperTwistingGains",
    "Switching",
    "SwitchingKind",
    "TDENFTSMCGains",
    "TVNFTSMCGains",
    "get",
]
