"""A self-contained HTML report of an optimisation job (the one a tire engineer shows).

:func:`render_report` turns a plain ``data`` dict and PNG images into one HTML
document: no external resources (the CSS is inline, images are
``data:image/png;base64,...`` URIs), every text escaped with :func:`html.escape`.
The raw data belong in a JSON file beside the report (the caller writes it).

Every section of :data:`REPORT_SECTIONS` is always present as
``<section id="..."><h2>...</h2>...</section>``; one whose data are absent holds a
single ``<p class="na">not available: <reason></p>``, so a parser finds every id.

``data`` schema (every key optional; SI values unless stated)
-------------------------------------------------------------
``title`` : str
    Report title.
``status`` : str
    Job status (``"succeeded"``, ``"failed"`` ...).
``best_error`` : float or None
    Best objective Err [%].
``stop_reason`` : str or None
    Why the optimizer stopped.
``verdict`` : dict, optional
    Validation verdict; ``"passed"`` (bool) is shown as PASS/FAIL, the other
    entries as a table.
``notes`` : list of str
    Remarks shown in the summary.
``settings`` : dict
    Optimizer strategy and settings, design variables with bounds, maneuvers,
    vehicle name, base tire name, seed ...; rendered as a (nested) table as given.
``generations`` : list of dict
    ``{number, best_error, median_error, size, mutation_rate}`` (errors in %,
    ``mutation_rate`` may be None).
``omc_table`` : list of dict
    A job result's ``{omc, target, value, error, weight, range}`` rows (SI;
    ``error`` is the criterion's Err term in %); shown in display units.
``maneuver_errors`` : dict
    ``maneuver -> Err_g`` [%] (:func:`analysis.validation.compare.maneuver_errors`);
    a maneuver passes below :data:`MANEUVER_ERROR_LIMIT`.
``signal_nrms`` : dict
    ``signal key -> NRMS`` [-] (``SignalComparison.values``).
``signal_nrms_notes`` : dict, optional
    ``signal key -> reason`` for values that could not be computed.
``nrms_tolerance`` : float
    Pass threshold of the signal NRMS [-] (default
    :data:`analysis.validation.compare.NRMS_TOLERANCE`).
``tire_curve_nrms`` : dict
    ``curve -> NRMS`` [-] (:func:`analysis.validation.compare.tire_curve_distance`).
``cv_identification`` : list of dict
    Rows of :func:`analysis.validation.compare.cv_identification`.
``wall_s`` : float
    Wall time of the job [s].
``evaluations`` : int
    Number of objective evaluations.
``generations_count`` : int
    Number of generations.
``machine`` : dict, optional
    Machine information (host, CPU, workers ...).
``unavailable`` : dict, optional
    ``section id -> reason`` shown instead of the default reason for absent data.

``images``: ``"convergence"`` and ``"tire_curves"`` go to their sections; every
other key is a maneuver overlay (key = maneuver run name) shown, in order, in
``overlays``.
"""

from __future__ import annotations

import base64
import html
import math
from collections.abc import Callable, Mapping, Sequence

from analysis.report.figures import CAPTIONS, PNG_SIGNATURE
from analysis.validation.compare import NRMS_TOLERANCE
from sim.omc import get_omc

#: Section ids in document order.
REPORT_SECTIONS: tuple[str, ...] = (
    "summary",
    "settings",
    "convergence",
    "omc",
    "maneuver_errors",
    "overlays",
    "signals",
    "tire_curves",
    "cv_identification",
    "run",
)
#: A maneuver's weighted mean deviation passes below this [%].
MANEUVER_ERROR_LIMIT = 1.0
#: Images with their own section (every other image is a maneuver overlay).
SECTION_IMAGES = ("convergence", "tire_curves")

_HEADINGS = {
    "summary": "Summary",
    "settings": "Settings",
    "convergence": "Convergence",
    "omc": "Objective maneuver criteria (OMC)",
    "maneuver_errors": "Error per maneuver",
    "overlays": "Maneuver overlays",
    "signals": "Signal comparison (NRMS)",
    "tire_curves": "Tire curves",
    "cv_identification": "Characteristic values (CV identification)",
    "run": "Run",
}
_DEFAULT_REASONS = {
    "summary": "no summary data",
    "settings": "no settings given",
    "convergence": "no generations recorded",
    "omc": "no OMC table (no best individual)",
    "maneuver_errors": "no OMC table (no best individual)",
    "overlays": "no maneuver runs with a reference tire",
    "signals": "no reference tire to compare with",
    "tire_curves": "no reference tire to compare with",
    "cv_identification": "no reference tire to compare with",
    "run": "no run statistics",
}
_CSS = """
body { font-family: system-ui, -apple-system, "Segoe UI", Helvetica, Arial, sans-serif;
       max-width: 1100px; margin: 1.5em auto; padding: 0 1em; color: #222; line-height: 1.4; }
h1 { font-size: 1.6em; margin-bottom: 0.2em; }
h2 { font-size: 1.25em; border-bottom: 1px solid #ccc; padding-bottom: 0.2em; margin-top: 1.6em; }
table { border-collapse: collapse; margin: 0.6em 0; font-size: 0.9em; }
th, td { border: 1px solid #ccc; padding: 0.25em 0.6em; text-align: left; vertical-align: top; }
th { background: #f2f2f2; }
td.num { text-align: right; font-variant-numeric: tabular-nums; }
td.pass { color: #176117; font-weight: 600; }
td.fail, span.fail { color: #a11; font-weight: 600; }
span.pass { color: #176117; font-weight: 600; }
table table { margin: 0; font-size: 1em; }
img { max-width: 100%; height: auto; display: block; margin: 0.5em 0; }
figure { margin: 1em 0; }
figcaption { font-size: 0.9em; color: #555; }
p.na { color: #777; font-style: italic; }
"""

Cell = tuple[str, str]  # (html, css class)


# ---------------------------------------------------------------------------------- primitives
def _e(text: object) -> str:
    """Escaped text."""
    return html.escape(str(text), quote=True)


def _fmt(value: object, digits: int = 4) -> str:
    """A value as plain text: numbers to ``digits`` significant digits."""
    if value is None:
        return "–"
    if isinstance(value, bool):
        return "yes" if value else "no"
    if isinstance(value, int):
        return str(value)
    if isinstance(value, float):
        if math.isnan(value):
            return "n/a"
        if math.isinf(value):
            return "∞" if value > 0 else "−∞"
        return f"{value:.{digits}g}"
    return str(value)


def _num(value: object, digits: int = 4) -> Cell:
    return _e(_fmt(value, digits)), "num"


def _text(value: object) -> Cell:
    return _e(_fmt(value)), ""


def _verdict(ok: bool | None) -> Cell:
    if ok is None:
        return "n/a", ""
    return ("pass", "pass") if ok else ("FAIL", "fail")


def _table(header: Sequence[str], rows: Sequence[Sequence[Cell]]) -> str:
    """A table; cells are ``(already escaped html, css class)``."""
    head = "".join(f"<th>{_e(h)}</th>" for h in header)
    body = []
    for row in rows:
        cells = "".join(f'<td class="{c}">{h}</td>' if c else f"<td>{h}</td>" for h, c in row)
        body.append(f"<tr>{cells}</tr>")
    return f"<table><thead><tr>{head}</tr></thead><tbody>{''.join(body)}</tbody></table>"


def _value_html(value: object) -> str:
    """Any settings value: dicts as key/value tables, lists of dicts as tables."""
    if isinstance(value, Mapping):
        if not value:
            return "–"
        rows = [((_e(k), ""), (_value_html(v), "")) for k, v in value.items()]
        return _table(["key", "value"], rows)
    if isinstance(value, (list, tuple)):
        if value and all(isinstance(v, Mapping) for v in value):
            keys = list(dict.fromkeys(k for v in value for k in v))
            rows = [[(_value_html(v.get(k)), "") for k in keys] for v in value]
            return _table([str(k) for k in keys], rows)
        return _e(", ".join(_fmt(v) for v in value)) if value else "–"
    return _e(_fmt(value))


def _img(png: bytes, alt: str) -> str:
    """An ``<img>`` with the PNG embedded as a base64 data URI.

    Raises
    ------
    ValueError
        The bytes are not a PNG file.
    """
    if not bytes(png[:8]) == PNG_SIGNATURE:
        raise ValueError(f"image {alt!r}: not PNG data")
    b64 = base64.b64encode(bytes(png)).decode("ascii")
    return f'<img src="data:image/png;base64,{b64}" alt="{_e(alt)}">'


def _na(reason: str) -> str:
    return f'<p class="na">not available: {_e(reason)}</p>'


def _present(value: object) -> bool:
    return value is not None and (not hasattr(value, "__len__") or len(value) > 0)


# ---------------------------------------------------------------------------------- sections
def _summary(data: Mapping, images: Mapping[str, bytes]) -> str | None:
    rows = [
        ((_e("status"), ""), _text(data.get("status"))),
        ((_e("best Err [%]"), ""), _num(data.get("best_error"))),
        ((_e("stop reason"), ""), _text(data.get("stop_reason"))),
    ]
    parts = [_table(["item", "value"], rows)]
    verdict = data.get("verdict")
    if isinstance(verdict, Mapping) and verdict:
        if "passed" in verdict:
            word, cls = ("PASS", "pass") if verdict["passed"] else ("FAIL", "fail")
            parts.append(f'<p>Verdict: <span class="{cls}">{word}</span></p>')
        rest = {k: v for k, v in verdict.items() if k != "passed"}
        if rest:
            parts.append(_value_html(rest))
    notes = data.get("notes") or []
    if notes:
        parts.append("<ul>" + "".join(f"<li>{_e(n)}</li>" for n in notes) + "</ul>")
    return "".join(parts)


def _settings(data: Mapping, images: Mapping[str, bytes]) -> str | None:
    settings = data.get("settings")
    return _value_html(settings) if _present(settings) else None


def _convergence(data: Mapping, images: Mapping[str, bytes]) -> str | None:
    gens = data.get("generations") or []
    png = images.get("convergence")
    if not gens and png is None:
        return None
    parts = [_img(png, "convergence") if png is not None else _na("no convergence figure")]
    rows = [
        [
            _num(g.get("number")),
            _num(g.get("best_error")),
            _num(g.get("median_error")),
            _num(g.get("size")),
            _num(g.get("mutation_rate")),
        ]
        for g in gens
    ]
    if rows:
        header = ["generation", "best Err [%]", "median Err [%]", "size", "mutation rate"]
        parts.append(_table(header, rows))
    return "".join(parts)


def _omc_display(name: str) -> tuple[str, Callable[[float], float]]:
    """Display unit and SI -> display conversion of an OMC (SI as is if unknown)."""

    try:
        d = get_omc(name)
    except (KeyError, ValueError):
        return "SI", float
    return d.display_unit, lambda v: float(d.to_display(v))


def _omc(data: Mapping, images: Mapping[str, bytes]) -> str | None:
    table = data.get("omc_table") or []
    if not table:
        return None
    rows = []
    for r in table:
        unit, conv = _omc_display(str(r.get("omc")))
        target, value = r.get("target"), r.get("value")
        rows.append([
            _text(r.get("omc")),
            _text(unit),
            _num(None if target is None else conv(target)),
            _num(None if value is None else conv(value)),
            _num(r.get("error")),
            _num(r.get("weight")),
        ])  # fmt: skip
    header = ["OMC", "unit", "target (reference)", "found", "error term [%]", "weight"]
    return _table(header, rows)


def _maneuver_errors(data: Mapping, images: Mapping[str, bytes]) -> str | None:
    errors = data.get("maneuver_errors") or {}
    if not errors:
        return None
    rows = []
    for name, err in errors.items():
        ok = None if err is None or math.isnan(err) else err < MANEUVER_ERROR_LIMIT
        rows.append([_text(name), _num(err), _verdict(ok)])
    header = ["maneuver", "error [%]", f"pass (< {MANEUVER_ERROR_LIMIT:g} %)"]
    return _table(header, rows)


def _overlays(data: Mapping, images: Mapping[str, bytes]) -> str | None:
    items = [(k, v) for k, v in images.items() if k not in SECTION_IMAGES]
    if not items:
        return None
    parts = []
    for name, png in items:
        caption = CAPTIONS.get(name, name)
        parts.append(f"<figure>{_img(png, name)}<figcaption>{_e(caption)}</figcaption></figure>")
    return "".join(parts)


def _signals(data: Mapping, images: Mapping[str, bytes]) -> str | None:
    values = data.get("signal_nrms") or {}
    if not values:
        return None
    tol = float(data.get("nrms_tolerance", NRMS_TOLERANCE))
    notes = data.get("signal_nrms_notes") or {}
    rows = []
    for key, v in values.items():
        ok = None if v is None or math.isnan(v) else v <= tol
        row = [_text(key), _num(None if v is None else 100.0 * v, 3), _num(100.0 * tol, 3),
               _verdict(ok)]  # fmt: skip
        if notes:
            row.append(_text(notes.get(key, "")))
        rows.append(row)
    header = ["signal", "NRMS [%]", "tolerance [%]", "pass"] + (["note"] if notes else [])
    intro = (
        "<p>NRMS = RMS(found − reference) / (max − min of the reference) over the common "
        "grid; pass if ≤ the tolerance.</p>"
    )
    return intro + _table(header, rows)


def _tire_curves(data: Mapping, images: Mapping[str, bytes]) -> str | None:
    values = data.get("tire_curve_nrms") or {}
    png = images.get("tire_curves")
    if not values and png is None:
        return None
    parts = [_img(png, "tire curves") if png is not None else _na("no tire-curve figure")]
    if values:
        parts.append(
            "<p>Reported only: the method matches the vehicle behaviour, not the tire curves.</p>"
        )
        rows = [[_text(k), _num(None if v is None else 100.0 * v, 3)] for k, v in values.items()]
        parts.append(_table(["curve", "NRMS [%]"], rows))
    return "".join(parts)


def _cv_identification(data: Mapping, images: Mapping[str, bytes]) -> str | None:
    table = data.get("cv_identification") or []
    if not table:
        return None
    rows = []
    for r in table:
        disp = "display_unit" in r
        sfx = "_display" if disp else ""
        diff = r.get("normalised_difference")
        rows.append([
            _text(r.get("cv")),
            _text(r.get("display_unit") if disp else r.get("unit")),
            _num(r.get("reference" + sfx)),
            _num(r.get("found" + sfx)),
            _num(r.get("bound_lo" + sfx)),
            _num(r.get("bound_hi" + sfx)),
            _num(None if diff is None else 100.0 * diff, 3),
            _verdict(r.get("identified")),
            _text(r.get("reference_outside_bounds")),
        ])  # fmt: skip
    header = ["CV", "unit", "reference", "found", "lower bound", "upper bound",
              "|found − ref| / (ub − lb) [%]", "identified",
              "reference outside bounds"]  # fmt: skip
    return _table(header, rows)


def _run(data: Mapping, images: Mapping[str, bytes]) -> str | None:
    keys = (("wall_s", "wall time [s]"), ("evaluations", "evaluations"),
            ("generations_count", "generations"))  # fmt: skip
    rows = [[_text(label), _num(data[k], 6)] for k, label in keys if data.get(k) is not None]
    machine = data.get("machine")
    if _present(machine):
        rows.append([_text("machine"), (_value_html(machine), "")])
    return _table(["item", "value"], rows) if rows else None


_BUILDERS: dict[str, Callable[[Mapping, Mapping[str, bytes]], str | None]] = {
    "summary": _summary,
    "settings": _settings,
    "convergence": _convergence,
    "omc": _omc,
    "maneuver_errors": _maneuver_errors,
    "overlays": _overlays,
    "signals": _signals,
    "tire_curves": _tire_curves,
    "cv_identification": _cv_identification,
    "run": _run,
}


def render_report(data: Mapping, images: Mapping[str, bytes] | None = None) -> str:
    """The report as one self-contained HTML document.

    Parameters
    ----------
    data:
        The report data (schema in the module docstring).
    images:
        ``name -> PNG bytes``: ``"convergence"``, ``"tire_curves"`` and one per
        maneuver overlay (e.g. :func:`analysis.report.figures.maneuver_pngs`).

    Returns
    -------
    str
        HTML5 text with a ``<section id=...>`` for every id in :data:`REPORT_SECTIONS`.

    Raises
    ------
    ValueError
        An image is not PNG data.
    """
    images = dict(images or {})
    unavailable = data.get("unavailable") or {}
    title = str(data.get("title") or "tireopt optimisation report")
    body = [f"<h1>{_e(title)}</h1>"]
    for sid in REPORT_SECTIONS:
        content = _BUILDERS[sid](data, images)
        if content is None:
            content = _na(unavailable.get(sid, _DEFAULT_REASONS[sid]))
        body.append(f'<section id="{sid}"><h2>{_e(_HEADINGS[sid])}</h2>{content}</section>')
    return (
        "<!DOCTYPE html>\n"
        '<html lang="en"><head><meta charset="utf-8">'
        '<meta name="generator" content="tireopt">'
        '<meta name="viewport" content="width=device-width, initial-scale=1">'
        f"<title>{_e(title)}</title><style>{_CSS}</style></head>\n"
        "<body>\n" + "\n".join(body) + "\n</body></html>\n"
    )
