"""Particle types: a type byte per SPH row (Phantom's ``iphase``), numbered as SWIFT's
``part_type`` so that each type is written to its own ``/PartTypeN`` snapshot group.

Gas (0) is evolved: density, hydro forces, integrated. Boundary particles (2, DualSPHysics'
"bound": walls, wavemakers, floating bodies) sit in the neighbour lists of the gas (fluid) but
are not integrated by the SPH equations. Sinks (3) are not SPH rows: they are few and live in a
:class:`lucy.state.sinks.Sinks` array set of their own (Phantom's ``xyzmh_ptmass``), written to
``/PartType3``.
"""

from __future__ import annotations

import numpy as np

GAS = 0
BOUNDARY = 2
SINK = 3
#: every type an SPH row may have
ROW_TYPES = (GAS, BOUNDARY)
#: the types the SPH integrators evolve
EVOLVED = (GAS,)
NAMES = {GAS: "gas", BOUNDARY: "boundary", SINK: "sink"}
#: length of the /Header NumPart_* and MassTable arrays (GADGET's six types)
NTYPES = 6


def group(ptype: int) -> str:
    """The snapshot group of a type: ``PartType0`` for gas."""
    return f"PartType{int(ptype)}"


def evolved_mask(ptype: np.ndarray) -> np.ndarray:
    """Rows the SPH integrators move (gas)."""
    return np.isin(ptype, EVOLVED)
