"""A design's MF parameters do not depend on the other designs it is translated with.

The translation solves fixed points and roots for a whole batch at once; a loop that kept
iterating every row until the last one settled (the pure-slip shift S_H in
``sim.tire.cv_inverse_slip._solve_pure``) moved a settled row's values at round-off level,
so the same CVs gave parameters that differed by up to 8e-11 relative (QBZ2) depending on the
batch. The optimizer's results, its cache and the service's library-against-service tests all
assume that an individual's tire is a function of its CVs alone.
"""

from __future__ import annotations

import numpy as np
import pytest

from sim.tire.cv_catalogue import cv_names, default_bounds
from sim.tire.cv_translate import cv_to_mf
from sim.tire.tir_io import read_tir
from tests.paths import MF52_TIR, MF61_TIR


@pytest.mark.parametrize("tir", [MF61_TIR, MF52_TIR], ids=lambda p: p.stem)
def test_each_design_alone_gives_the_same_bits_as_in_the_batch(tir):
    base = read_tir(tir).to_batch()
    names = cv_names(base.version)
    lb, ub = default_bounds(names)
    cvs = lb + (ub - lb) * np.random.default_rng(3).random((24, len(names)))
    together = cv_to_mf(cvs, base, names)
    assert together.feasible.any(), "no feasible design: the test would compare only the base"
    for i in range(cvs.shape[0]):
        alone = cv_to_mf(cvs[i : i + 1], base, names)
        assert alone.feasible[0] == together.feasible[i]
        assert alone.reasons[0] == together.reasons[i]
        for key, values in together.params.values.items():
            a, b = np.asarray(values)[i], np.asarray(alone.params.values[key])[0]
            assert np.array_equal(a, b, equal_nan=True), (i, key, a, b)
