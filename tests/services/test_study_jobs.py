"""Analyses as service jobs: a sensitivity and a correlation study through the coordinator.

Reference: the analysis libraries run by hand on ``sim.evaluate`` (no database, executor or
batching): :func:`analysis.sensitivity.sobol_analysis` with the simulator as its function,
and :func:`analysis.correlation.correlation_matrices` over the same Sobol designs. The study
job, evaluated in batches by two worker processes, must give the same numbers.
"""

from __future__ import annotations

import numpy as np
import pytest
from pydantic import ValidationError
from sqlalchemy import select

from services.coordinator import Coordinator
from services.db.models import Individual, Job, JobEvent
from services.jobs import create_job
from services.spec import JobSpec
from services.states import JobStatus
from tests.paths import MF61_TIR

RAMP = {"name": "ramp_steer", "settings": {"rate_deg_s": 8, "delta_h_max_deg": 120}}
CVS = ["ky_nom", "mu_y_nom"]
OMC = ["beta_delta_4", "ay_max", "delta_h_4"]


def spec(kind: str, n: int, **study) -> dict:
    return {
        "kind": kind,
        "base_tire": {"tir": MF61_TIR.read_text()},
        "maneuvers": [RAMP],
        "design_variables": [{"cv": c} for c in CVS],
        "study": {"n": n, "omc": OMC, **study},
        "seed": 3,
    }


def _run(service, executor, data: dict) -> tuple[Job, list[Individual], list[JobEvent]]:
    db, settings = service
    with db.transaction() as s:
        job_id = create_job(s, 1, JobSpec.model_validate(data), settings).id
    status = Coordinator(db, executor, settings).run_until_finished(job_id, timeout_s=300)
    with db.transaction() as s:
        job = s.get(Job, job_id)
        rows = list(s.scalars(select(Individual).where(Individual.job_id == job_id)))
        evs = list(s.scalars(select(JobEvent).where(JobEvent.job_id == job_id)))
        s.expunge_all()
    assert status == JobStatus.COMPLETED, job.error_message
    return job, rows, evs


def _simulate(x: np.ndarray) -> np.ndarray:
    from sim.evaluation import evaluate
    from sim.tire.tir_io import read_tir

    base = read_tir(MF61_TIR).to_batch()
    return evaluate(x, base, maneuvers=[(RAMP["name"], RAMP["settings"])], omc=OMC,
                    cv_names=CVS).omc  # fmt: skip


def test_sensitivity_job_equals_the_library_analysis(service, executor):
    """n = 16: 64 designs in batches; every index and interval equals the library run's
    (rel 1e-12); one individual event per design and no optimizer generation after the
    sample; the physics holds: K_y dominates β/δ_H at 4 m/s², μ_y dominates a_y,max."""
    from analysis.sensitivity import sobol_analysis
    from sim.tire.cv_catalogue import default_bounds

    job, rows, evs = _run(service, executor, spec("sensitivity", 16, n_bootstrap=50))
    res = job.result
    assert res["kind"] == "sensitivity" and res["best_error"] is None
    assert len(rows) == 16 * (len(CVS) + 2) == res["evaluations"]
    assert {r.generation for r in rows} == {0}
    assert sum(e.kind == "individual" for e in evs) == len(rows)
    lb, ub = default_bounds(CVS)
    ref = sobol_analysis(_simulate, CVS, lb, ub, n=16, seed=3, n_bootstrap=50,
                         output_names=OMC)  # fmt: skip
    got = res["analysis"]["omc"]
    for j, o in enumerate(OMC):
        for key, arr in (("S1", ref.S1), ("ST", ref.ST), ("S1_conf", ref.S1_conf),
                         ("ST_conf", ref.ST_conf)):  # fmt: skip
            for i, c in enumerate(CVS):
                assert got[o][key][c] == pytest.approx(arr[j, i], rel=1e-12, abs=1e-15), (o, key)
    st = {o: got[o]["ST"] for o in OMC}
    assert st["beta_delta_4"]["ky_nom"] > st["beta_delta_4"]["mu_y_nom"]
    assert st["ay_max"]["mu_y_nom"] > st["ay_max"]["ky_nom"]
    assert isinstance(res["analysis"]["recommendation"], str)


def test_correlation_job_equals_the_library_analysis(service, executor):
    """n = 24 Sobol designs: the Pearson/Spearman matrices equal the library's on the same
    designs; the diagonal is 1; the minimal set is a subset of the OMC with no kept pair above
    the threshold."""
    from analysis.correlation import correlation_matrices, sobol_design
    from sim.tire.cv_catalogue import default_bounds

    job, _rows, _ = _run(service, executor, spec("correlation", 24, threshold=0.9))
    a = job.result["analysis"]
    lb, ub = default_bounds(CVS)
    ref = correlation_matrices(_simulate(sobol_design(lb, ub, 24, 3)), OMC)
    for key in ("pearson", "spearman"):
        np.testing.assert_allclose(np.array(a[key], dtype=float), ref[key], rtol=1e-12)
        assert np.allclose(np.diag(np.array(a[key], dtype=float)), 1.0)
    kept = a["minimal_set"]
    assert set(kept) <= set(OMC) and kept
    sp = np.array(a["spearman"], dtype=float)
    idx = [OMC.index(k) for k in kept]
    off = np.abs(sp[np.ix_(idx, idx)] - np.eye(len(idx)))
    assert np.all(off <= 0.9)


def test_metamodel_job_equals_the_library_fit(service, executor):
    """n = 32 Sobol designs, MLP, 4 folds: the job's Table VIII figures and gate verdicts per
    OMC equal :func:`analysis.metamodel.fit_metamodel` on the same designs simulated
    directly (rel 1e-9); the gated list is exactly the accepted verdicts."""
    from analysis.correlation import sobol_design
    from analysis.metamodel import fit_metamodel
    from sim.tire.cv_catalogue import default_bounds

    job, rows, _ = _run(service, executor, spec("metamodel", 32, model="mlp", folds=4))
    res = job.result
    assert res["kind"] == "metamodel" and len(rows) == 32
    a = res["analysis"]
    lb, ub = default_bounds(CVS)
    X = sobol_design(lb, ub, 32, 3)
    ref = fit_metamodel(X, _simulate(X), CVS, OMC, kind="mlp", lb=lb, ub=ub, k=4, seed=3)
    for o in OMC:
        for key, v in ref.quality[o].to_dict().items():
            if v is None:
                assert a["quality"][o][key] is None, (o, key)
            else:
                assert a["quality"][o][key] == pytest.approx(v, rel=1e-9, abs=1e-12), (o, key)
        assert a["verdicts"][o] == ref.verdicts[o].to_dict()
    assert a["gated"] == [o for o in OMC if a["verdicts"][o]["accepted"]]
    assert a["model"] == "mlp" and a["folds"] == 4 and a["gate"]["min_r"] == 0.99


@pytest.mark.parametrize(
    ("change", "needle"),
    [
        ({"kind": "sensitivity", "study": {"n": 24}}, "power of 2"),
        ({"kind": "sensitivity", "targets": [{"omc": "ay_max", "value": 9.0}]}, "no 'targets'"),
        ({"kind": "optimize", "study": {"n": 16}}, "study: only for kind"),
        ({"kind": "correlation", "study": {"n": 16, "omc": ["mfdd"]}}, "needs maneuver"),
        ({"kind": "sensitivity", "study": {"n": 65536}}, "exceeds the server's cap"),
        ({"kind": "survey"}, "kind"),
        ({"kind": "metamodel", "study": {"n": 32, "model": "svm"}}, "study.model"),
        ({"kind": "metamodel", "study": {"n": 32, "folds": 1}}, "study.folds"),
    ],
)
def test_bad_study_specs_name_the_field(change, needle):
    data = {**spec("sensitivity", 16), **change}
    if data["kind"] == "optimize":
        data["targets"] = [{"omc": "ay_max", "value": 9.0}]
    with pytest.raises(ValidationError) as exc:
        JobSpec.model_validate(data)
    assert needle in str(exc.value), str(exc.value)
