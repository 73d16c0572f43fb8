"""Designs whose CVs may differ between the front and the rear axle.

One job: turn ``(B, n)`` CV vectors with *labels* into the tires of ``B`` vehicles. A label is
a CV name (the CV of the tire on all four wheels) or ``"<cv>@front"`` / ``"<cv>@rear"`` (that
axle's tire only). A design with any axle label mounts two tires per vehicle: the front tire
gets the plain and the ``@front`` CVs, the rear tire the plain and the ``@rear`` ones, each
translated onto the same base tire by :func:`sim.tire.cv_translate.cv_to_mf`; what a tire is
not given it inherits from the base (as for one tire). The double-track model takes the pair
as it is (:func:`sim.vehicle.double_track.simulate`).

Why: a vehicle change that shifts the axle loads (mass at the rear, a longer wheelbase) moves
the balance of the two axles; a tire on all four wheels can only answer it through its load
dependence, a per-axle design directly (ADR 0015).
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from sim.tire.cv_translate import cv_to_mf
from sim.tire.parameters import MFParameterBatch

#: The axles a label may name.
AXLES: tuple[str, ...] = ("front", "rear")
#: Separator between a CV name and its axle in a label.
AXLE_SEPARATOR = "@"

#: One tire batch on all four wheels, or a ``(front, rear)`` pair of batches.
TireSet = MFParameterBatch | tuple[MFParameterBatch, MFParameterBatch]


def split_label(label: str) -> tuple[str, str | None]:
    """``"ky_nom@rear" -> ("ky_nom", "rear")``; ``"ky_nom" -> ("ky_nom", None)``.

    Raises
    ------
    ValueError
        An axle other than :data:`AXLES` (the message names the label).
    """
    name, sep, axle = label.partition(AXLE_SEPARATOR)
    if not sep:
        return label, None
    if axle not in AXLES:
        raise ValueError(
            f"design variable '{label}': unknown axle '{axle}' (expected one of {', '.join(AXLES)})"
        )
    return name, axle


def axle_label(cv: str, axle: str | None) -> str:
    """The label of CV ``cv`` on ``axle`` (``None`` or ``"both"``: all four wheels)."""
    if axle in (None, "both"):
        return cv
    split_label(f"{cv}{AXLE_SEPARATOR}{axle}")  # validates the axle
    return f"{cv}{AXLE_SEPARATOR}{axle}"


def is_per_axle(labels: Sequence[str] | None) -> bool:
    """Whether any label names an axle."""
    return labels is not None and any(split_label(lb)[1] is not None for lb in labels)


def axle_columns(labels: Sequence[str]) -> dict[str, tuple[list[int], list[str]]]:
    """``{axle: (columns, cv names)}`` of each axle's tire (plain labels on both).

    Raises
    ------
    ValueError
        A CV given twice for the same axle (e.g. ``ky_nom`` and ``ky_nom@rear``).
    """
    out: dict[str, tuple[list[int], list[str]]] = {a: ([], []) for a in AXLES}
    for j, label in enumerate(labels):
        name, axle = split_label(label)
        for a in AXLES if axle is None else (axle,):
            cols, names = out[a]
            if name in names:
                raise ValueError(f"design variable '{label}': CV '{name}' given twice for the "
                                 f"{a} axle")  # fmt: skip
            cols.append(j)
            names.append(name)
    return out


def design_tires(
    designs: np.ndarray, base_tire: MFParameterBatch, labels: Sequence[str] | None
) -> tuple[TireSet, np.ndarray, list[str]]:
    """Tires of ``B`` CV designs: ``(tires, feasible (B,), reasons)``.

    ``labels=None`` or labels without an axle: one tire per vehicle (``cv_to_mf``). With
    axle labels: a ``(front, rear)`` pair; an individual is feasible when both of its tires
    are, and its reason names the axle.
    """
    cvs = np.atleast_2d(np.asarray(designs, dtype=float))
    if not is_per_axle(labels):
        tr = cv_to_mf(cvs, base_tire, labels)
        return tr.params, np.asarray(tr.feasible, dtype=bool), list(tr.reasons)
    assert labels is not None
    b = cvs.shape[0]
    cols = axle_columns(labels)
    (fc, fn), (rc, rn) = cols["front"], cols["rear"]
    if fn == rn:  # the same CVs on both axles: one translation of 2B rows (its cost is fixed)
        tr = cv_to_mf(np.vstack([cvs[:, fc], cvs[:, rc]]), base_tire, fn)
        front, rear = tr.params.take(np.arange(b)), tr.params.take(np.arange(b, 2 * b))
        ok = np.asarray(tr.feasible, dtype=bool)
        ok_f, ok_r, why_f, why_r = ok[:b], ok[b:], tr.reasons[:b], tr.reasons[b:]
    else:
        tf, trr = cv_to_mf(cvs[:, fc], base_tire, fn), cv_to_mf(cvs[:, rc], base_tire, rn)
        front, rear = tf.params, trr.params
        ok_f, ok_r = np.asarray(tf.feasible, dtype=bool), np.asarray(trr.feasible, dtype=bool)
        why_f, why_r = tf.reasons, trr.reasons
    reasons = [
        "; ".join(f"{a} tire: {w}" for a, w in (("front", why_f[i]), ("rear", why_r[i])) if w)
        for i in range(b)
    ]
    return (front, rear), ok_f & ok_r, reasons


def tire_count(tires: TireSet) -> int:
    """``B``: the vehicles a tire set equips."""
    return tires.size if isinstance(tires, MFParameterBatch) else tires[0].size


def take(tires: TireSet, idx: np.ndarray) -> TireSet:
    """The vehicles ``idx`` of a tire set."""
    if isinstance(tires, MFParameterBatch):
        return tires.take(idx)
    return tires[0].take(idx), tires[1].take(idx)
