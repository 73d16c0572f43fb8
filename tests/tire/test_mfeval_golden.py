"""Point-by-point agreement with MFeval 4.0 (``../shared/reference/mfeval``).

The reference README states the tolerances: every force, moment, stiffness and
relaxation output within 1e-6 relative (absolute floor 1e-6 near zero). The MF
6.2 and MF 5.2 loaded radius came from a Nelder-Mead minimisation with TolX
1e-6, so ``rho``/``Rl`` are compared with 1e-6 m and ``Cz`` with 1e-4 relative.

Each CSV is evaluated in ONE call: every sweep is a row of the batch
(the same tire repeated), the points of the sweep run along the second axis,
which also exercises the batched input layout ``(B, N)``.
"""

from __future__ import annotations

import csv

import numpy as np
import pytest

from sim.tire.magic_formula import evaluate
from sim.tire.tir_io import read_tir
from tests.paths import MF52_TIR, MF61_TIR, MF62_TIR, MFEVAL_REFERENCE

TIRE_FILES = {"mf61": MF61_TIR, "mf62": MF62_TIR, "mf52": MF52_TIR}
GRIDS = {
    "mf61": (
        "pure_lateral",
        "pure_longitudinal",
        "combined",
        "pressure_lateral",
        "pressure_longitudinal",
    ),
    "mf62": (
        "pure_lateral",
        "pure_longitudinal",
        "combined",
        "pressure_lateral",
        "pressure_longitudinal",
    ),
    "mf52": ("pure_lateral", "pure_longitudinal", "combined"),
}
CASES = [(tag, grid) for tag, grids in GRIDS.items() for grid in grids]

# reference column -> our output name
COLUMNS = {
    "Fx": "Fx",
    "Fy": "Fy",
    "Fz": "Fz",
    "Mx": "Mx",
    "My": "My",
    "Mz": "Mz",
    "Re": "Re",
    "2a": "2a",
    "t": "t",
    "mux": "mux",
    "muy": "muy",
    "omega": "omega",
    "2b": "2b",
    "Mzr": "Mzr",
    "Cx": "Cx",
    "Cy": "Cy",
    "Kya": "Kya",
    "sigmax": "sigmax",
    "sigmay": "sigmay",
    "iKya": "iKya",
    "Kxk": "Kxk",
    "rho": "rho",
    "Rl": "Rl",
    "Cz": "Cz",
}
REL, ABS_FLOOR = 1e-6, 1e-6


def load_reference(tag: str, grid: str) -> dict[str, np.ndarray]:
    """Columns of one golden CSV, reshaped to (n_sweeps, n_points)."""
    with open(MFEVAL_REFERENCE / f"{tag}_{grid}.csv", newline="") as fh:
        rows = list(csv.reader(fh))
    names = [h.split("[")[0] for h in rows[0]]
    data = np.array([[float(v) for v in r] for r in rows[1:]])
    n_sweeps = len(np.unique(data[:, 0]))
    assert data.shape[0] % n_sweeps == 0
    order = np.argsort(data[:, 0], kind="stable")
    data = data[order]
    return {n: data[:, i].reshape(n_sweeps, -1) for i, n in enumerate(names)}


@pytest.fixture(scope="module", params=CASES, ids=[f"{t}-{g}" for t, g in CASES])
def case(request):
    tag, grid = request.param
    ref = load_reference(tag, grid)
    tire = read_tir(TIRE_FILES[tag])
    n_sweeps = ref["sweep"].shape[0]
    batch = tire.to_batch().tile(n_sweeps)
    out = evaluate(
        batch,
        ref["in_Fz"],
        ref["in_kappa"],
        ref["in_alpha"],
        ref["in_gamma"],
        ref["in_Vx"],
        ref["in_P"],
    ).as_dict()
    out["2a"], out["2b"] = 2 * out["a"], 2 * out["b"]
    return tag, grid, ref, out


def tolerance(tag: str, column: str, ref: np.ndarray) -> np.ndarray:
    if tag in ("mf62", "mf52") and column in ("rho", "Rl"):
        return np.full(ref.shape, 1e-6)  # metres (fminsearch TolX in MFeval)
    if tag in ("mf62", "mf52") and column == "Cz":
        return 1e-4 * np.abs(ref)
    return np.maximum(REL * np.abs(ref), ABS_FLOOR)


@pytest.mark.parametrize("column", list(COLUMNS))
def test_output_matches_mfeval(case, column):
    tag, grid, ref, out = case
    expected = ref[column]
    got = out[COLUMNS[column]]
    if column == "iKya" and "longitudinal" in grid:
        # alpha is constant along these sweeps: dFy/dalpha is +-Inf or NaN in MFeval, and the
        # same forward difference must give the same non-finite pattern here
        np.testing.assert_array_equal(np.isnan(got), np.isnan(expected))
        np.testing.assert_array_equal(np.isposinf(got), np.isposinf(expected))
        np.testing.assert_array_equal(np.isneginf(got), np.isneginf(expected))
        return
    err = np.abs(got - expected)
    tol = tolerance(tag, column, expected)
    worst = np.unravel_index(np.argmax(err / tol), err.shape)
    assert np.all(err <= tol), (
        f"{tag} {grid} {column}: worst point {worst} got {got[worst]!r} "
        f"expected {expected[worst]!r} (|err| {err[worst]:.3e} > tol {tol[worst]:.3e})"
    )


def test_reference_sanity_values_mf61():
    """The README's hand checks at FNOMIN = 6752 N (independent of the CSVs)."""
    tire = read_tir(MF61_TIR).to_batch()
    out = evaluate(tire, 6752.0, 0.0, 0.0, 0.0, 16.6)
    assert out.Kya[0] == pytest.approx(-141694.3, abs=0.1)
    assert out.Kxk[0] == pytest.approx(339976.4, abs=0.1)
    assert out.Fy[0] == pytest.approx(-158.0, abs=0.05)
    assert out.Mz[0] == pytest.approx(16.95, abs=0.005)
    # a fine search for the peak |Fy| near -6.42 deg gives 6886.6 N
    alpha = np.deg2rad(np.linspace(-7.5, -5.5, 4001))[None, :]
    fy = evaluate(tire, 6752.0, 0.0, alpha, 0.0, 16.6, extras=False).Fy[0]
    i = int(np.argmax(fy))
    assert fy[i] == pytest.approx(6886.6, abs=0.1)
    assert np.rad2deg(alpha[0, i]) == pytest.approx(-6.42, abs=0.01)


def test_reference_sanity_values_mf52():
    tire = read_tir(MF52_TIR).to_batch()
    out = evaluate(tire, 9416.6, 0.0, 0.0, 0.0, 15.0)
    assert out.Kya[0] * np.pi / 180 == pytest.approx(-1240.95, abs=0.01)
    assert out.Kxk[0] == pytest.approx(157021.8, abs=0.1)
    assert out.My[0] == pytest.approx(-37.67, abs=0.005)
