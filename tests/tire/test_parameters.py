"""MFParameterBatch construction and the kernel's parameter index."""

from __future__ import annotations

import numpy as np
import pytest

from sim.tire import mf_index
from sim.tire.magic_formula import evaluate
from sim.tire.parameters import MFParameterBatch, version_of_fittyp
from sim.tire.tir_io import read_tir
from tests.paths import MF52_TIR, MF61_TIR


def test_index_constants_match_names():
    for i, name in enumerate(mf_index.NAMES):
        assert getattr(mf_index, name) == i
    assert len(set(mf_index.NAMES)) == len(mf_index.NAMES)


@pytest.mark.parametrize(
    ("fittyp", "version"), [(5, "5.2"), (6, "5.2"), (21, "5.2"), (61, "6.1"), (62, "6.2")]
)
def test_fittyp_selects_version(fittyp, version):
    assert version_of_fittyp(fittyp) == version


@pytest.mark.parametrize("fittyp", [4, 60, 6.5])
def test_unknown_fittyp_is_rejected_by_value(fittyp):
    with pytest.raises(ValueError, match=f"FITTYP = {fittyp!r}"):
        version_of_fittyp(fittyp)


def test_batch_of_mixed_versions_is_rejected():
    p61 = read_tir(MF61_TIR).params
    p52 = p61 | read_tir(MF52_TIR).params  # same keys, FITTYP 6
    with pytest.raises(ValueError, match="one MF version"):
        MFParameterBatch.from_dicts([p61, p52])
    with pytest.raises(ValueError, match="parameter set 1 lacks"):
        MFParameterBatch.from_dicts([p61, {"FITTYP": 61.0}])


def test_missing_coefficient_is_named():
    params = dict(read_tir(MF61_TIR).params)
    del params["QSX3"]
    batch = MFParameterBatch.from_dict(params)
    with pytest.raises(KeyError, match="QSX3"):
        evaluate(batch, 4000.0, 0.0, 0.0, 0.0, 20.0)


def test_tile_repeat_take_replace_shapes():
    base = read_tir(MF61_TIR).to_batch()
    tiled = base.tile(3).replace(PKY1=np.array([1.0, 2.0, 3.0]))
    assert tiled.size == 3 and tiled["PKY1"].tolist() == [1.0, 2.0, 3.0]
    rep = tiled.repeat(4)
    assert rep["PKY1"].tolist() == [1.0] * 4 + [2.0] * 4 + [3.0] * 4
    assert tiled.take([2, 0])["PKY1"].tolist() == [3.0, 1.0]
    assert tiled.row(1)["PKY1"] == 2.0 and base["PKY1"][0] != 2.0  # replace copies


def test_concat_stacks_in_order_and_rejects_mixed_batches():
    b = read_tir(MF61_TIR).to_batch().replace(PKY1=np.array([-10.0]))
    c = read_tir(MF61_TIR).to_batch()
    both = MFParameterBatch.concat([b, c, b])
    assert both.size == 3 and both.version == b.version
    assert both["PKY1"].tolist() == [-10.0, float(c["PKY1"][0]), -10.0]
    assert set(both.values) == set(c.values)
    with pytest.raises(ValueError, match=r"batch 1: MF 5\.2"):
        MFParameterBatch.concat([c, read_tir(MF52_TIR).to_batch()])
