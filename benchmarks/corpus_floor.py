"""Which MF terms set each corpus tire's error floor (issue 22, item 6; a diagnosis, not a test).

The quick validation searches the design CVs on a *generic* base tire
(:func:`analysis.validation.case.neutral_base_text`). A point it could find is the real tire's
own CVs translated onto that base; its Err against the real tire's OMC is the *design-set
floor*. This script measures, for every case of a corpus run of ``bench_corpus.py`` (which
supplies the job's targets, weights and ranges, so the figures are in the units of the
reported Err):

* ``design``: the floor of the validation's design CVs (the job's ``cvs``);
* ``catalogue``: the floor of every CV the tire's version defines (what the catalogue can
  carry at all);
* ``+ GROUP``: the catalogue clone with the real tire's own values of one group of MF
  parameters copied in (:data:`MF_GROUPS`): how much of the floor that group explains — the
  MF terms no CV reaches;
* the three single CVs whose addition to the design set lowers its floor most.

``--select K`` then chooses, greedily on the **tuning part only**, K CVs of the catalogue to
add to the design set (each step the CV that lowers the sum of the tuning cases' floors most)
and reports the floors of both parts for every step. Writes ``docs/corpus-floor.md`` and
``benchmarks/corpus_floor.json``.

Run: ``.venv/bin/python benchmarks/corpus_floor.py --runs DIR [--select K]`` with ``DIR``
the ``--out`` of ``benchmarks/bench_corpus.py`` (its cases' ``result.json``). About 2 min.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))

#: Groups of MF parameters (name prefixes; digits follow) copied from the real tire.
MF_GROUPS: dict[str, tuple[str, ...]] = {
    "lateral pure (PCY PDY PEY PKY PHY PVY PPY)": ("PCY", "PDY", "PEY", "PKY", "PHY", "PVY", "PPY"),
    "lateral combined (RBY RCY REY RHY)": ("RBY", "RCY", "REY", "RHY"),
    "kappa-induced side force (RVY)": ("RVY",),
    "aligning (QBZ QCZ QDZ QEZ QHZ PPZ SSZ)": ("QBZ", "QCZ", "QDZ", "QEZ", "QHZ", "PPZ", "SSZ"),
    "longitudinal pure (PCX PDX PEX PKX PHX PVX PPX)": (
        "PCX",
        "PDX",
        "PEX",
        "PKX",
        "PHX",
        "PVX",
        "PPX",
    ),
    "longitudinal combined (RBX RCX REX RHX)": ("RBX", "RCX", "REX", "RHX"),
    "relaxation (PTX PTY, carcass stiffness)": (
        "PTX",
        "PTY",
        "PCFX",
        "PCFY",
        "LATERAL_STIFFNESS",
        "LONGITUDINAL_STIFFNESS",
    ),
    "vertical and rolling radius": (
        "VERTICAL_STIFFNESS",
        "VERTICAL_DAMPING",
        "Q_V",
        "Q_FZ",
        "Q_FCX",
        "Q_FCY",
        "Q_CAM",
        "PFZ",
        "BREFF",
        "DREFF",
        "FREFF",
        "Q_RE",
    ),
    "overturning and rolling moments (QSX QSY)": ("QSX", "QSY"),
    "scaling factors (L*)": ("L",),
}


#: Floor counted for a case whose clone misses a criterion or cannot be realised (selection).
UNREALISED = 1000.0


def _is_in(name: str, prefixes: tuple[str, ...]) -> bool:
    """``name`` belongs to a group: a prefix followed by digits (or the exact name; ``L``:
    the scaling factors, all upper-case names starting with L)."""
    for p in prefixes:
        if p == "L":
            if name.startswith("L") and name.isupper() and name not in ("LONGVL",):
                return True
        elif name == p or (name.startswith(p) and name[len(p) :].isdigit()):
            return True
    return False


class Case:
    """One corpus case: the real tire, its generic base, the car and the job's objective."""

    def __init__(self, row: dict, result: dict) -> None:
        from analysis.validation.case import neutral_base_text
        from sim.tire.tir_io import parse_tir, read_tir
        from sim.vehicle.parameters import DEFAULT_VEHICLE, VehicleParameters

        self.row = row
        real_file = read_tir(ROOT / row["tire_file"])
        self.real = real_file.to_batch()
        self.base = parse_tir(neutral_base_text(real_file)).to_batch()
        self.car = (DEFAULT_VEHICLE if row["car"] == "midsize_default"
                    else VehicleParameters.from_json(ROOT / row["car_file"]))  # fmt: skip
        table = [t for t in result["omc_table"] if t["weight"] > 0]
        self.omc = [t["omc"] for t in table]
        self.targets = np.array([t["target"] for t in table])
        self.scale = np.array([t["weight"] * 100.0 / t["range"] for t in table])
        self.design = list(result["cvs"])

    def clone(self, names: list[str]) -> tuple[dict[str, float] | None, str]:
        """MF values of the real tire's ``names`` CVs on the base (None, reason if not)."""
        from analysis.validation.case import clone_on_base

        params, _used, why = clone_on_base(self.real, self.base, names=names)
        return (None, why) if why else (params.row(0), "")

    def errors(self, tires: list[dict[str, float]]) -> np.ndarray:
        """Err (%) of each MF parameter set (one batched simulation; nan: a criterion missing)."""
        import sim
        from analysis.validation.case import VALIDATION_MANEUVERS
        from sim.tire.parameters import MFParameterBatch

        batch = MFParameterBatch.from_dicts(tires)
        ev = sim.evaluate(batch, vehicle=self.car, maneuvers=list(VALIDATION_MANEUVERS),
                          omc=self.omc)  # fmt: skip
        return np.sum(np.abs(ev.omc - self.targets) * self.scale, axis=1)


def diagnose(case: Case, extra_top: int = 3) -> dict:
    """The floors of one case (module docstring)."""
    from sim.tire.cv_catalogue import cv_names

    catalogue = list(cv_names(case.real.version))
    design_p, design_why = case.clone(case.design)
    cat_p, cat_why = case.clone(catalogue)
    real = case.real.row(0)
    tires, labels = [real], ["real"]
    if design_p is not None:
        tires.append(design_p)
        labels.append("design")
    if cat_p is not None:
        tires.append(cat_p)
        labels.append("catalogue")
        for g, prefixes in MF_GROUPS.items():
            tires.append({**cat_p, **{k: v for k, v in real.items() if _is_in(k, prefixes)}})
            labels.append(g)
    terms: list[str] = []
    if cat_p is not None:  # the single MF terms of every group, each copied alone
        prefixes = tuple(x for g in MF_GROUPS.values() for x in g)
        terms = [k for k, v in real.items() if _is_in(k, prefixes) and k in cat_p
                 and abs(v - cat_p[k]) > 1e-12 * max(1.0, abs(v))]  # fmt: skip
        for k in terms:
            tires.append({**cat_p, k: real[k]})
    extra = [n for n in catalogue if n not in case.design]
    ext_labels = []
    for n in extra:
        p, _ = case.clone([*case.design, n])
        if p is not None:
            tires.append(p)
            ext_labels.append(n)
    err = case.errors(tires)
    term_err = err[len(labels) : len(labels) + len(terms)]
    err = np.concatenate([err[: len(labels)], err[len(labels) + len(terms) :]])
    by = dict(zip(labels + ext_labels, (float(e) for e in err), strict=True))
    out = {"case": case.row["case"], "part": case.row["part"], "found": case.row["best_error"],
           "real": by["real"], "design": by.get("design"), "design_note": design_why,
           "catalogue": by.get("catalogue"), "catalogue_note": cat_why,
           "groups": {g: by[g] for g in MF_GROUPS if g in by}}  # fmt: skip
    order = np.argsort(np.where(np.isfinite(term_err), term_err, np.inf))[:extra_top]
    out["mf_terms"] = [{"term": terms[i], "floor": float(term_err[i])} for i in order
                       if np.isfinite(term_err[i])]  # fmt: skip
    base = by.get("design")
    if base is not None:
        gains = sorted(((base - by[n], n) for n in ext_labels if np.isfinite(by[n])),
                       reverse=True)  # fmt: skip
        out["best_extra_cvs"] = [{"cv": n, "floor": by[n]} for _g, n in gains[:extra_top]]
    return out


def select(cases: list[Case], k: int) -> list[dict]:
    """Greedy forward selection of ``k`` catalogue CVs on the tuning cases (module docstring).

    A case whose clone is infeasible or misses a criterion counts :data:`UNREALISED`."""
    from sim.tire.cv_catalogue import cv_names

    tuning = [c for c in cases if c.row["part"] == "tuning"]
    chosen: list[str] = []
    steps = []
    pool = [
        n for n in cv_names("5.2") if n in cv_names("6.1") and all(n not in c.design for c in cases)
    ]  # every corpus version

    def floors(sets: list[list[str]], group: list[Case]) -> np.ndarray:
        """``(len(sets), len(group))`` floors (nan: not realisable), one simulation per case."""
        out = np.full((len(sets), len(group)), np.nan)
        for j, c in enumerate(group):
            tires, rows = [], []
            for i, names in enumerate(sets):
                p, _ = c.clone([*c.design, *names])
                if p is not None:
                    tires.append(p)
                    rows.append(i)
            if tires:
                out[rows, j] = c.errors(tires)
        return out

    ids = [c.row["case"] for c in cases]
    current = floors([[]], cases)[0]
    steps.append({"added": None, "floors": dict(zip(ids, current.tolist(), strict=True))})
    for _ in range(k):
        cand = [n for n in pool if n not in chosen]
        f = floors([[*chosen, n] for n in cand], tuning)
        total = np.where(np.isfinite(f), f, UNREALISED).sum(axis=1)
        i = int(np.argmin(total))
        chosen.append(cand[i])
        current = floors([chosen], cases)[0]
        steps.append({"added": cand[i], "floors": dict(zip(ids, current.tolist(), strict=True))})
        print(json.dumps({"added": cand[i], "tuning_sum": float(total[i])}), flush=True)
    return steps


def _f(x: float | None) -> str:
    return "–" if x is None or not np.isfinite(x) else f"{x:.3g}"


def render(rows: list[dict], steps: list[dict] | None) -> str:
    lines = [
        "# What sets each corpus tire's error floor",
        "",
        "Generated by `benchmarks/corpus_floor.py` from a run of `benchmarks/bench_corpus.py`",
        "(the job's targets, weights and ranges: Err in the units of `corpus-validation.md`).",
        "*Design floor*: the real tire's own values of the validation's design CVs on the",
        "generic base. *Catalogue floor*: every CV the catalogue defines for its version.",
        "*+ group*: the catalogue clone with the real tire's own values of that group of MF",
        "parameters copied in — the floor left once those terms are right; the group that",
        "lowers it most holds the MF terms no CV reaches; *MF terms*: the three single",
        "parameters that lower it most when copied alone. *Found*: the quick validation's Err.",
        "",
    ]
    groups = list(MF_GROUPS)
    short = [g.split(" (")[0] for g in groups]
    for part in ("tuning", "held-out"):
        sel = [r for r in rows if r["part"] == part]
        lines += [f"## {part.capitalize()} tires", "",
                  "| case | found | design floor | catalogue floor | " + " | ".join(
                      f"+ {s}" for s in short) + " | MF terms that set the floor (catalogue "
                  "floor with the real value) | best single extra CVs (design floor) |",
                  "|" + "---|" * (6 + len(groups))]  # fmt: skip
        for r in sel:
            g = r["groups"]
            extra = ", ".join(f"{e['cv']} ({_f(e['floor'])})" for e in r.get("best_extra_cvs", []))
            mf = ", ".join(f"{e['term']} ({_f(e['floor'])})" for e in r.get("mf_terms", []))
            lines.append(
                f"| {r['case']} | {_f(r['found'])} | {_f(r['design'])} | {_f(r['catalogue'])} | "
                + " | ".join(_f(g.get(x)) for x in groups)
                + f" | {mf} | {extra} |"
            )
        notes = [f"- {r['case']}: {r['design_note'] or r['catalogue_note']}" for r in sel
                 if r["design_note"] or r["catalogue_note"]]  # fmt: skip
        if notes:
            lines += ["", "Not realisable on the generic base:", "", *notes]
        lines.append("")
    lines += ["Groups: " + "; ".join(groups) + ".", ""]
    if steps:
        cases = list(steps[0]["floors"])
        part = {r["case"]: r["part"] for r in rows}
        lines += ["## Greedy CV selection on the tuning part", "",
                  "Each step adds the catalogue CV that lowers the sum of the tuning cases'",
                  "design floors most; the held-out cases are only reported.", "",
                  "| step | added CV | tuning floor median / max | held-out floor median / max |",
                  "|---|---|---|---|"]  # fmt: skip
        for i, s in enumerate(steps):
            cols = []
            for p in ("tuning", "held-out"):
                v = np.array([s["floors"][c] for c in cases if part[c] == p], dtype=float)
                v = v[np.isfinite(v)]
                cols.append(f"{np.median(v):.3g} / {v.max():.3g}" if v.size else "–")
            lines.append(f"| {i} | {s['added'] or '(the design set)'} | {cols[0]} | {cols[1]} |")
        lines.append("")
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--runs", type=Path, required=True, help="bench_corpus.py --out")
    ap.add_argument("--select", type=int, default=0, help="greedy CVs to choose (tuning part)")
    ap.add_argument("--only", nargs="*", default=None, help="case ids (car/tire)")
    ap.add_argument("--no-write", action="store_true", help="print only")
    args = ap.parse_args(argv)

    sys.path.insert(0, str(ROOT / "benchmarks"))
    from bench_corpus import cases as corpus_cases

    split = json.loads((ROOT / "corpus" / "split.json").read_text(encoding="utf-8"))
    todo = [c for c in corpus_cases(split) if args.only is None or c["case"] in args.only]
    loaded, rows = [], []
    for c in todo:
        res = args.runs / c["case"].replace("/", "__") / "result.json"
        if not res.exists():
            print(f"corpus_floor: {c['case']}: no {res}", file=sys.stderr)
            return 2
        result = json.loads(res.read_text(encoding="utf-8"))
        case = Case({**c, "best_error": result["best_error"]}, result)
        loaded.append(case)
        row = diagnose(case)
        rows.append(row)
        print(json.dumps({k: row[k] for k in ("case", "found", "design", "catalogue")}),
              flush=True)  # fmt: skip
    steps = select(loaded, args.select) if args.select else None
    text = render(rows, steps)
    if args.no_write:
        print(text)
    else:
        (ROOT / "docs" / "corpus-floor.md").write_text(text, encoding="utf-8")
        (ROOT / "benchmarks" / "corpus_floor.json").write_text(
            json.dumps({"rows": rows, "selection": steps}, indent=1) + "\n", encoding="utf-8"
        )
        print("wrote docs/corpus-floor.md and benchmarks/corpus_floor.json")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
