"""``tireopt ratings``: from drivers' subjective ratings to target OMC
(:mod:`analysis.ratings`; the method's Fig. 1 and Table IV)."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Annotated

import typer

from cli.errors import fail, guarded


@guarded
def ratings_command(
    data: Annotated[Path, typer.Option("--data", help="CSV: one tire per row, a rating column "
                                       "and OMC columns (SI) or a 'tire' column of .tir paths.")],
    out: Annotated[Path, typer.Option("--out", help="Output directory (created).")],
    rating: Annotated[str, typer.Option("--rating", help="Name of the rating column.")] = "rating",
    desired: Annotated[float | None, typer.Option(
        "--desired", help="Rating to propose target OMC for.")] = None,
    omc: Annotated[str | None, typer.Option(
        "--omc", help="Comma-separated OMC to use (default: every OMC column / of the maneuvers).")
    ] = None,
    maneuvers: Annotated[str | None, typer.Option(
        "--maneuvers", help="Maneuvers simulated for a 'tire' column (default: ramp + step).")
    ] = None,
    kind: Annotated[str, typer.Option("--kind", help="Model of the proposal: linear or mlp.")
    ] = "linear",
    reference: Annotated[str | None, typer.Option(
        "--reference", help="Label of the tire the proposal stays closest to (default: mean).")
    ] = None,
    seed: Annotated[int, typer.Option("--seed", help="Seed of the ANN and its Sobol sample.")
    ] = 0,
    threshold: Annotated[float, typer.Option(
        "--threshold", help="|r| above which of two OMC the one less tied to the rating is "
        "set aside.")] = 0.9,
) -> None:  # fmt: skip
    """Correlate OMC with ratings, fit linear and ANN models, rank the OMC, propose targets."""
    # deferred: CLI start-up: a command's dependencies load when it runs, not for tireopt --help
    from analysis.ratings import (
        RatingsError,
        analyse_ratings,
        load_ratings_csv,
        ratings_png,
        targets_spec,
    )

    # deferred: CLI start-up: a command's dependencies load when it runs, not for tireopt --help
    from services.reports import json_safe

    if kind not in ("linear", "mlp"):
        fail(f"--kind: 'linear' or 'mlp', got {kind!r}")
    if out.exists() and not out.is_dir():
        fail(f"--out: not a directory: {out}")
    split = lambda s: None if s is None else [x.strip() for x in s.split(",") if x.strip()]  # noqa: E731
    try:
        d = load_ratings_csv(data, rating, split(omc), split(maneuvers))
        if not 0 < threshold <= 1:
            fail(f"--threshold: must be in (0, 1], got {threshold:g}")
        result = analyse_ratings(d, desired, kind, reference, seed, threshold)
    except RatingsError as exc:
        fail(str(exc))
    out.mkdir(parents=True, exist_ok=True)
    (out / "ratings.json").write_text(json.dumps(json_safe(result), indent=2) + "\n")
    (out / "ratings.png").write_bytes(ratings_png(result))
    lin = result["models"]["linear"]
    typer.echo(f"{len(d.labels)} tires, {len(d.names)} OMC, rating '{rating}'")
    typer.echo(
        f"{'OMC':28s} {'Pearson r':>10s} {'Spearman':>10s} {'b per sigma':>12s} {'share':>7s}"
    )
    dropped = {x["name"]: x for x in result["independent"]["dropped"]}
    for c in result["correlations"]:
        n = c["omc"]
        r = "–" if c["pearson"] is None else f"{c['pearson']:+.3f}"
        s = "–" if c["spearman"] is None else f"{c['spearman']:+.3f}"
        if n in dropped:
            why = f"redundant with {dropped[n]['kept']} (r {dropped[n]['r']:+.2f})"
            typer.echo(f"{n:28s} {r:>10s} {s:>10s}  {why}")
            continue
        typer.echo(f"{n:28s} {r:>10s} {s:>10s} {lin['coefficients_per_sigma'][n]:>+12.4g} "
                   f"{100 * lin['shares'][n]:>6.1f}%")  # fmt: skip
    for name, m in result["models"].items():
        q = m["out_of_sample"]
        typer.echo(f"{name}: {q['scheme']} R² {q['r2']:.3f}, R {q['r']:.3f}")
    typer.echo(f"linear ridge term {lin['ridge']:.3g} (least leave-one-out error)")
    if desired is not None:
        p = result["proposal"]
        (out / "targets.json").write_text(json.dumps(targets_spec(result), indent=2) + "\n")
        typer.echo(
            f"proposal for rating {desired:g} ({kind}, closest to {p['reference']}): model "
            f"{p['predicted']:.4g}, other model {p['predicted_by_other_model']:.4g}"
        )
        for t in p["targets"]:
            typer.echo(f"  {t['omc']:28s} {t['value']:>12.5g}  ({t['change_sigma']:+.2f} sigma)")
        typer.echo(f"wrote {out / 'targets.json'} (the 'targets' of a job spec)")
    typer.echo(f"wrote {out / 'ratings.json'}, {out / 'ratings.png'}")
