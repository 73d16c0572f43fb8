"""A tire without offsets or asymmetries, for symmetry and linear-range tests."""

from __future__ import annotations

from collections.abc import Mapping

from sim.tire.parameters import MFParameterBatch

#: MF coefficients that create offsets or left/right, drive/brake asymmetry (ply-steer,
#: conicity, shifted combined-slip weighting, residual torque, Fx lever arm, and the
#: camber terms QDZ3, QBZ4 of the trail, which have no |γ| in MF 6.1 and so are odd in γ).
OFFSET_COEFFICIENTS = (
    "PHY1", "PHY2", "PVY1", "PVY2", "PEY3", "PHX1", "PHX2", "PVX1", "PVX2", "PEX4", "RHX1",
    "RHY1", "RHY2", "RBY3", "RVY1", "RVY2", "RVY3", "RVY4", "RVY5", "RVY6", "QHZ1", "QHZ2",
    "QDZ6", "QDZ7", "QEZ4", "SSZ1", "SSZ2", "QSX1", "QDZ3", "QBZ4",
)  # fmt: skip


def symmetric(params: Mapping[str, float]) -> MFParameterBatch:
    """A batch of one tire: ``params`` with every offset coefficient set to zero."""
    return MFParameterBatch.from_dict(dict(params) | dict.fromkeys(OFFSET_COEFFICIENTS, 0.0))
