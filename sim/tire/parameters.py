"""Batches of Magic Formula parameter sets.

A :class:`MFParameterBatch` holds ``B`` complete MF parameter sets of one model
version as a mapping ``name -> ndarray of shape (B,)``. The leading axis is the
tire (individual) everywhere in ``sim``: a single tire is a batch of one, and
``120 tires x 4 wheels`` is a batch of 480.

Names are the ``.tir`` keys (``PKY1``, ``FNOMIN``, ``UNLOADED_RADIUS`` ...),
values are SI (N, m, s, rad, Pa), exactly as :mod:`sim.tire.tir_io` returns
them after unit conversion and default filling.
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from types import SimpleNamespace
from typing import Literal

import numpy as np

MFVersion = Literal["5.2", "6.1", "6.2"]

#: FITTYP values and the equation set they select (MFeval 4.0 semantics: only
#: FITTYP 6 selects the MF 5.2 branches; 5 and 21 are MF 5.x/PAC2002 files and
#: are evaluated with the same MF 5.2 equations).
FITTYP_VERSION: dict[int, MFVersion] = {5: "5.2", 6: "5.2", 21: "5.2", 61: "6.1", 62: "6.2"}


def version_of_fittyp(fittyp: float) -> MFVersion:
    """Return the MF version ('5.2', '6.1', '6.2') that FITTYP selects.

    Raises
    ------
    ValueError
        If ``fittyp`` is not one of 5, 6, 21, 61, 62.
    """
    key = int(fittyp)
    if key != fittyp or key not in FITTYP_VERSION:
        allowed = ", ".join(str(k) for k in sorted(FITTYP_VERSION))
        raise ValueError(f"FITTYP = {fittyp!r} is not supported (allowed: {allowed})")
    return FITTYP_VERSION[key]


@dataclass(frozen=True)
class MFParameterBatch:
    """``B`` Magic Formula parameter sets of one version, stored column-wise.

    Attributes
    ----------
    version:
        Equation set: ``'5.2'`` (FITTYP 5/6/21), ``'6.1'`` or ``'6.2'``.
    values:
        ``name -> float64 array of shape (B,)``. Every array has the same length.
    """

    version: MFVersion
    values: Mapping[str, np.ndarray]
    _views: dict[int, SimpleNamespace] = field(
        default_factory=dict, init=False, repr=False, compare=False
    )
    _matrices: dict[int, np.ndarray] = field(
        default_factory=dict, init=False, repr=False, compare=False
    )

    def __post_init__(self) -> None:
        sizes = {np.shape(v) for v in self.values.values()}
        if len(sizes) > 1:
            raise ValueError(f"parameter arrays have different shapes: {sorted(sizes)}")
        if sizes and len(next(iter(sizes))) != 1:
            raise ValueError("parameter arrays must be one-dimensional (leading axis = tire)")

    # ------------------------------------------------------------------ construction
    @classmethod
    def from_dicts(
        cls, params: Iterable[Mapping[str, float]], version: MFVersion | None = None
    ) -> MFParameterBatch:
        """Stack per-tire parameter dicts (all with the same keys) into a batch.

        ``version`` defaults to the one selected by the (common) ``FITTYP``.
        """
        rows = list(params)
        if not rows:
            raise ValueError("at least one parameter set is required")
        keys = [k for k, v in rows[0].items() if _is_number(v)]
        for i, row in enumerate(rows[1:], start=1):
            missing = [k for k in keys if k not in row]
            if missing:
                raise ValueError(f"parameter set {i} lacks {missing[:5]}")
        values = {k: np.array([float(r[k]) for r in rows], dtype=float) for k in keys}
        if version is None:
            fittyps = np.unique(values["FITTYP"]) if "FITTYP" in values else []
            versions = {version_of_fittyp(f) for f in fittyps}
            if len(versions) != 1:
                raise ValueError(f"a batch needs one MF version, got {sorted(versions)}")
            version = versions.pop()
        return cls(version=version, values=values)

    @classmethod
    def from_dict(cls, params: Mapping[str, float]) -> MFParameterBatch:
        """A batch of one tire."""
        return cls.from_dicts([params])

    @classmethod
    def concat(cls, batches: Sequence[MFParameterBatch]) -> MFParameterBatch:
        """The tires of ``batches`` as one batch, in order.

        Raises ValueError unless all share the MF version and the parameter names.
        """
        first = batches[0]
        for i, b in enumerate(batches[1:], start=1):
            if b.version != first.version or set(b.values) != set(first.values):
                raise ValueError(f"batch {i}: MF {b.version} or its parameter names differ "
                                 f"from batch 0 (MF {first.version})")  # fmt: skip
        return cls(first.version, {k: np.concatenate([b.values[k] for b in batches])
                                   for k in first.values})  # fmt: skip

    # ------------------------------------------------------------------ access
    @property
    def size(self) -> int:
        """Number of parameter sets ``B``."""
        return len(next(iter(self.values.values())))

    def __len__(self) -> int:
        return self.size

    def __getitem__(self, name: str) -> np.ndarray:
        return self.values[name]

    def __contains__(self, name: object) -> bool:
        return name in self.values

    def view(self, ndim: int = 1) -> SimpleNamespace:
        """Attribute access to the parameters reshaped to ``(B, 1, ..., 1)`` (``ndim`` axes).

        Built once per batch and ``ndim`` and cached: the model's hot path reads
        ~200 coefficients per call.
        """
        ns = self._views.get(ndim)
        if ns is None:
            shape = (self.size,) + (1,) * (ndim - 1)
            ns = SimpleNamespace(**{k: v.reshape(shape) for k, v in self.values.items()})
            self._views[ndim] = ns
        return ns

    def matrix(self, names: tuple[str, ...]) -> np.ndarray:
        """Parameters as a C-contiguous ``(B, len(names))`` float64 matrix (cached).

        Raises
        ------
        KeyError
            Naming the first parameter of ``names`` the batch lacks.
        """
        key = hash(names)
        m = self._matrices.get(key)
        if m is None:
            missing = [n for n in names if n not in self.values]
            if missing:
                raise KeyError(f"MF parameter {missing[0]!r} is missing from the parameter set")
            m = np.ascontiguousarray(np.stack([self.values[n] for n in names], axis=1))
            self._matrices[key] = m
        return m

    def names(self) -> list[str]:
        return list(self.values)

    def row(self, i: int) -> dict[str, float]:
        """Parameter set ``i`` as a plain ``{name: float}`` dict."""
        return {k: float(v[i]) for k, v in self.values.items()}

    # ------------------------------------------------------------------ derivation
    def take(self, index: np.ndarray | list[int] | slice) -> MFParameterBatch:
        """Sub-batch (or repetition) by integer index along the tire axis."""
        return MFParameterBatch(self.version, {k: v[index] for k, v in self.values.items()})

    def repeat(self, n: int) -> MFParameterBatch:
        """Each tire repeated ``n`` times consecutively (e.g. ``n=4`` wheels)."""
        return MFParameterBatch(self.version, {k: np.repeat(v, n) for k, v in self.values.items()})

    def tile(self, n: int) -> MFParameterBatch:
        """The whole batch repeated ``n`` times: shape ``(n*B,)``."""
        return MFParameterBatch(self.version, {k: np.tile(v, n) for k, v in self.values.items()})

    def replace(self, **arrays: np.ndarray | float) -> MFParameterBatch:
        """New batch with some parameters replaced (scalars broadcast to ``(B,)``)."""
        b = self.size
        new = dict(self.values)
        for k, v in arrays.items():
            arr = np.broadcast_to(np.asarray(v, dtype=float), (b,)).copy()
            new[k] = arr
        return MFParameterBatch(self.version, new)


def _is_number(v: object) -> bool:
    return isinstance(v, (int, float, np.floating, np.integer)) and not isinstance(v, bool)
