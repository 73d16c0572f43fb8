"""Per-individual values and missing-value reasons of one maneuver's criteria."""

from __future__ import annotations

from collections.abc import Iterator

import numpy as np


class CriterionTable:
    """Criteria of one maneuver for ``B`` individuals, built by an extractor.

    Every criterion is a ``(B,)`` float array in SI units plus a ``(B,)`` array of
    reasons: ``""`` where the value is present, otherwise ``"<name>: <cause>"``
    and the value is NaN. A value that comes out non-finite without a declared
    cause is set to NaN with the reason ``"<name>: value not finite"``, so a NaN
    never appears without an explanation and ``inf`` never appears at all.
    """

    def __init__(self, size: int) -> None:
        self.size = int(size)
        self._values: dict[str, np.ndarray] = {}
        self._reasons: dict[str, np.ndarray] = {}

    def put(self, name: str, value: np.ndarray | float, *missing: tuple[np.ndarray, str]) -> None:
        """Store criterion ``name``.

        Parameters
        ----------
        name:
            Catalogue name of the criterion.
        value:
            ``(B,)`` (or scalar) value in SI units.
        missing:
            ``(mask, cause)`` pairs: where ``mask`` is True the criterion is missing;
            the first matching cause (in the given order) becomes the reason.
        """
        v = np.array(np.broadcast_to(np.asarray(value, dtype=float), (self.size,)))
        r = np.full(self.size, "", dtype=object)
        for mask, cause in missing:
            m = np.broadcast_to(np.asarray(mask, dtype=bool), (self.size,))
            r[m & (r == "")] = f"{name}: {cause}"
            v[m] = np.nan
        bad = ~np.isfinite(v) & (r == "")
        r[bad] = f"{name}: value not finite"
        v[~np.isfinite(v)] = np.nan
        self._values[name] = v
        self._reasons[name] = r

    def invalidate(self, mask: np.ndarray, cause: str, override: bool = False) -> None:
        """Mark every criterion missing where ``mask`` (B,) is True.

        With ``override`` the cause replaces an earlier reason (a root cause such as
        invalid input); otherwise an earlier reason is kept.
        """
        m = np.asarray(mask, dtype=bool)
        for name, v in self._values.items():
            r = self._reasons[name]
            r[m if override else m & (r == "")] = f"{name}: {cause}"
            v[m] = np.nan

    def names(self) -> list[str]:
        """The criteria stored so far, in insertion order."""
        return list(self._values)

    def value(self, name: str) -> np.ndarray:
        """``(B,)`` SI values of ``name`` (NaN where missing)."""
        return self._values[name]

    def reason(self, name: str) -> np.ndarray:
        """``(B,)`` reasons of ``name`` (``""`` where present)."""
        return self._reasons[name]

    def __iter__(self) -> Iterator[str]:
        return iter(self._values)

    def __contains__(self, name: object) -> bool:
        return name in self._values
