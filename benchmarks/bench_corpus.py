"""Quick validation of every corpus tire on the default car, and two tires on every other car.

For each case of ``corpus/split.json`` (every tire on ``midsize_default``; the tuning and the
held-out tire chosen for each other car) this runs the product's command,
``tireopt validate --quick --tire T --vehicle V --out DIR --quiet``, in a subprocess, and
collects from its ``result.json``: total Err, the worst maneuver and its error, the verdict,
the largest tire-curve NRMS (Fy, Fx at FNOMIN and 0.5 FNOMIN), the mean and largest OMC
deviation in resolutions (comparable across runs, ADR 0018), the criteria dropped on
generation 0, the simulations and the wall time. Tuning and held-out tires are reported
apart. Writes ``docs/corpus-validation.md`` and ``benchmarks/corpus_results.json``.

Run: ``.venv/bin/python benchmarks/bench_corpus.py [--out DIR] [--resume] [--only ID ...]
[--part tuning|held-out] [--strategy S [--settings JSON]] [--cvs CVS] [--json FILE]``
(``--resume`` reuses the ``result.json`` of cases already run in ``DIR``; a variant — a
part, a strategy, a design set — writes its rows to ``--json`` and leaves the docs alone).
About 1–2 min per case on 2 cores; 18 cases.
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
TIREOPT = Path(sys.executable).with_name("tireopt")
FORCE_CURVES = ("Fy(alpha)", "Fx(kappa)")


def cases(split: dict) -> list[dict]:
    """``[{case, car, car_file, tire, tire_file, part}]`` in run order."""
    tires = {t["id"]: t for t in split["tires"]}
    out = []
    for car in split["cars"]:
        for tid in car["tires"]:
            t = tires[tid]
            out.append({"case": f"{car['id']}/{tid}", "car": car["id"], "car_file": car["file"],
                        "tire": tid, "tire_file": t["file"], "part": t["part"],
                        "class": t["class"]})  # fmt: skip
    return out


def run_case(case: dict, out: Path, resume: bool, optimizer: list[str] | None = None) -> dict:
    """Run (or reuse) one case; the figures of the module docstring."""
    d = out / case["case"].replace("/", "__")
    result = d / "result.json"
    wall = None
    if not (resume and result.exists()):
        d.mkdir(parents=True, exist_ok=True)
        t0 = time.perf_counter()
        cmd = [str(TIREOPT), "validate", "--quick", "--quiet", "--tire",
               str(ROOT / case["tire_file"]), "--out", str(d)]  # fmt: skip
        if case["car"] != "midsize_default":
            cmd += ["--vehicle", str(ROOT / case["car_file"])]
        cmd += optimizer or []
        proc = subprocess.run(cmd, capture_output=True, text=True, cwd=ROOT)
        wall = time.perf_counter() - t0
        if proc.returncode != 0:
            return {**case, "failed": (proc.stderr.strip().splitlines() or ["?"])[-1]}
    r = json.loads(result.read_text(encoding="utf-8"))
    gen0 = _generation0(d / "tireopt.db")
    floor, floor_note = design_set_floor(case, r)
    val, norm = r["validation"], r.get("normalisation") or {}
    errs = {g: v for g, v in r["maneuver_errors"].items() if v is not None}
    worst = max(errs, key=errs.get) if errs else None
    curves = {k: v for k, v in val["tire_curve_nrms"].items() if k.startswith(FORCE_CURVES)}
    return {
        **case,
        "best_error": r["best_error"],
        "worst_maneuver": worst,
        "worst_maneuver_error": errs.get(worst),
        "passed": val["verdict"]["passed"],
        "summary": val["verdict"]["summary"],
        "force_curve_nrms_max": max(curves.values()) if curves else None,
        "mz_curve_nrms_max": max(
            (v for k, v in val["tire_curve_nrms"].items() if k.startswith("Mz")), default=None
        ),
        "mean_deviation_resolutions": norm.get("mean_deviation_resolutions"),
        "max_deviation_resolutions": norm.get("max_deviation_resolutions"),
        "dropped": sorted(norm.get("dropped") or {}),
        "outside_bounds": val["verdict"]["true CVs outside the design bounds"],
        "gen0_complete": gen0,
        "design_set_floor": floor,
        "design_set_floor_note": floor_note,
        "simulations": r["evaluations"],
        "stop_reason": r["stop_reason"],
        "wall_s": wall if wall is not None else val["total_wall_s"],
    }


def design_set_floor(case: dict, r: dict) -> tuple[float | None, str]:
    """Err of the real tire's own values of the job's design CVs on the job's base tire (the
    generic base), with the job's targets, weights and ranges: a point of the design space.
    Above 1 %: the design set cannot reproduce the tire (MF terms no CV reaches, or true CVs
    outside the box, not clipped); below the found Err: the search missed it. ``(None,
    reason)`` if the real tire's CVs cannot be realised on the base."""
    import math

    from corpus_floor import Case

    c = Case({**case, "best_error": r["best_error"]}, r)
    params, why = c.clone(c.design)
    if params is None:
        return None, why
    err = float(c.errors([params])[0])
    if not math.isfinite(err):
        return None, "a criterion is missing for the real CVs on the base"
    return err, ""


def _generation0(db: Path) -> str | None:
    """``"complete/total"`` designs of generation 0 (a design is incomplete when its CVs are
    unrealisable or a criterion is missing: it then gets the missing-criterion penalty)."""
    import sqlite3

    if not db.exists():
        return None
    con = sqlite3.connect(f"file:{db}?mode=ro", uri=True)
    try:
        total, bad = con.execute(
            "SELECT count(*), sum(error >= 1e5) FROM individuals WHERE generation = 0"
        ).fetchone()
    finally:
        con.close()
    return f"{total - (bad or 0)}/{total}"


def _f(x, fmt: str) -> str:
    return "–" if x is None else format(x, fmt)


def table(rows: list[dict]) -> list[str]:
    head = (
        "| case | class | total Err % | worst maneuver (%) | verdict | curve NRMS Fy/Fx (Mz) "
        "| dev. in resolutions mean / max | design-set floor % | gen-0 complete | sims | wall s "
        "| stop |"
    )
    lines = [head, "|" + "---|" * 12]
    for r in rows:
        if "failed" in r:
            lines.append(f"| {r['case']} | {r['class']} | FAILED: {r['failed']} |||||||||| ")
            continue
        lines.append(
            f"| {r['case']} | {r['class']} | {_f(r['best_error'], '.3g')} | "
            f"{r['worst_maneuver']} ({_f(r['worst_maneuver_error'], '.3g')}) | "
            f"{'PASSED' if r['passed'] else 'FAILED'} | {_f(r['force_curve_nrms_max'], '.1%')} "
            f"({_f(r['mz_curve_nrms_max'], '.1%')}) | "
            f"{_f(r['mean_deviation_resolutions'], '.2f')} / "
            f"{_f(r['max_deviation_resolutions'], '.2f')} | {_f(r.get('design_set_floor'), '.3g')}"
            f" | {r.get('gen0_complete')} | "
            f"{r['simulations']} | "
            f"{_f(r['wall_s'], '.0f')} | {r['stop_reason']} |"
        )
    return lines


def summary(rows: list[dict]) -> str:
    ok = [r for r in rows if "failed" not in r]
    if not ok:
        return "no case ran"
    errs = sorted(r["best_error"] for r in ok)
    med = errs[len(errs) // 2]
    passed = sum(r["passed"] for r in ok)
    return (f"{passed} of {len(rows)} passed; total Err median {med:.3g} %, worst {errs[-1]:.3g}"
            f" %; mean deviation {sum(r['mean_deviation_resolutions'] for r in ok) / len(ok):.2f}"
            " resolutions")  # fmt: skip


def render(rows: list[dict], split: dict) -> str:
    lines = [
        "# Quick validation over the tire and car corpus",
        "",
        "Generated by `benchmarks/bench_corpus.py` (regenerate after a change to the validation,",
        "the bounds or the normalisation). Each case is `tireopt validate --quick` of a corpus",
        "tire on a corpus car (`corpus/split.json`: the split was fixed before any tuning,",
        f"seed {split['seed']}). *Dev. in resolutions*: |OMC − target| / resolution",
        "(`sim.omc.resolution`), a figure that does not depend on the first generation.",
        "*Curve NRMS*: the largest of Fy(α), Fx(κ) at FNOMIN and 0.5 FNOMIN (Mz in brackets).",
        "*Design-set floor*: Err of the real tire's own values of the job's design CVs on the",
        "generic base (not clipped: a true CV outside the box counts as it is), with the job's",
        "ranges and weights. Below the found Err: the search missed a point the design set has.",
        "*Gen-0 complete*: designs of the first generation with every criterion (the others are",
        "unrealisable CV combinations or lack a criterion, e.g. no yaw-rate overshoot).",
        "",
    ]
    for part in ("tuning", "held-out"):
        sel = [r for r in rows if r["part"] == part]
        lines += [f"## {part.capitalize()} tires", "", summary(sel), "", *table(sel), ""]
    dropped = sorted({d for r in rows for d in r.get("dropped", [])})
    outside = sorted({f"{r['case']}: {', '.join(r['outside_bounds'])}" for r in rows
                      if r.get("outside_bounds")})  # fmt: skip
    lines += ["## Notes", "", f"Criteria dropped on generation 0 (spread below resolution): "
              f"{', '.join(dropped) or 'none'}.", ""]  # fmt: skip
    if outside:
        lines += ["True CVs outside the default bounds:", ""] + [f"- {o}" for o in outside]
    unreal = sorted({f"{r['tire']}: {r['design_set_floor_note']}" for r in rows
                     if r.get("design_set_floor_note")})  # fmt: skip
    if unreal:
        lines += ["", "Design-set floor not computable (the real tire's CVs are not realisable "
                  "on the generic base):", ""] + [f"- {u}" for u in unreal]  # fmt: skip
    return "\n".join(lines) + "\n"


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", type=Path, default=Path("/tmp/tireopt-corpus"))
    ap.add_argument("--resume", action="store_true")
    ap.add_argument("--only", nargs="*", default=None, help="case ids (car/tire) to run")
    ap.add_argument("--part", choices=("tuning", "held-out"), help="only this part's cases")
    ap.add_argument("--strategy", help="validate --strategy (default: the validation's)")
    ap.add_argument("--settings", help="validate --settings (JSON, with --strategy)")
    ap.add_argument("--cvs", help="validate --cvs (the design CVs; '+a,b' adds to the default)")
    ap.add_argument("--json", type=Path, help="write the rows here (a variant: docs untouched)")
    args = ap.parse_args()
    split = json.loads((ROOT / "corpus" / "split.json").read_text(encoding="utf-8"))
    todo = [c for c in cases(split) if (args.only is None or c["case"] in args.only)
            and (args.part is None or c["part"] == args.part)]  # fmt: skip
    optimizer = (["--strategy", args.strategy] if args.strategy else []) + (
        ["--settings", args.settings] if args.settings else []) + (
        ["--cvs", args.cvs] if args.cvs else [])  # fmt: skip
    rows = []
    for c in todo:
        row = run_case(c, args.out, args.resume, optimizer)
        rows.append(row)
        print(json.dumps({k: row.get(k) for k in ("case", "part", "best_error", "worst_maneuver",
                                                   "passed", "simulations", "wall_s",
                                                   "failed")}), flush=True)  # fmt: skip
    if args.json is not None:
        args.json.write_text(json.dumps(rows, indent=1) + "\n", encoding="utf-8")
    elif args.only is None and args.part is None and not optimizer:
        (ROOT / "benchmarks" / "corpus_results.json").write_text(
            json.dumps(rows, indent=1) + "\n", encoding="utf-8"
        )
        (ROOT / "docs" / "corpus-validation.md").write_text(render(rows, split), encoding="utf-8")
        print("wrote docs/corpus-validation.md and benchmarks/corpus_results.json")


if __name__ == "__main__":
    main()
