"""The human-readable adjustment report (``--format table``), rendered with rich."""

from __future__ import annotations

from typing import Any

import numpy as np

from roorient.cli.report_format import (
    NOISE,
    clean_num,
    factors,
    fixed,
    num,
    p_text,
    pairs,
    scaled,
    show_id,
    value_of,
)
from roorient.readings import label, reading_numbers


def flatten(res: Any, angle_unit: str = "rad", elements: str = "dependent") -> dict[str, Any]:
    """One CSV row per model: a result object (or a failed model), in the record's units.
    ``elements``: the element set of the run (``--elements``), whose names a failed
    model's empty columns carry (a result carries its own)."""
    from roorient.elements import element_set
    from roorient.result import FailedModel

    row: dict[str, Any] = {"model": res.model, "status": res.status, "n": res.n,
                           "redundancy": max(res.n - 5, 0) if isinstance(res, FailedModel)
                           else res.redundancy}
    if isinstance(res, FailedModel):
        names = element_set(elements).names
        empty = ["m0", "x_d", "y_d", "z_d"] + [p + n + s for p in ("", "base_")
                                             for n in names for s in ("", "_std")] \
            + ["correction_" + n for n in names]
        row.update({k: None for k in empty})
        row.update({k: None for k in ("sigma0", "sigma0_source", "global_T", "global_p",
                                      "global_passed", "test", "critical_value",
                                      "largest_point", "outliers", "locatable",
                                      "verdict", "verdict_point")})
        row.update({"snooped": "", "robust_iterations": None, "rejected": "",
                    "condition": None, "max_correlation": None, "angle_unit": angle_unit,
                    "error": res.error})
        return row
    es = res.element_set
    k = factors(angle_unit, es)
    row["m0"] = res.m0
    row.update(zip(("x_d", "y_d", "z_d"), res.centre))
    for x, std, prefix in ((res.x, res.std, ""), (res.base_x, res.base_std, "base_")):
        values = scaled(x, k)
        stds = [None] * 5 if std is None else scaled(std, k)
        for name, v, s in zip(es.names, values, stds):
            row[prefix + name] = v
            row[prefix + name + "_std"] = s
    # what to set on the projectors: minus the base-centred elements (as the record)
    row.update(("correction_" + name, None if v is None else -v + 0.0)
               for name, v in zip(es.names, scaled(res.base_x, k)))
    row["sigma0"] = res.sigma0
    row["sigma0_source"] = res.sigma0_source
    gt = res.global_test
    row["global_T"] = None if gt is None else gt.statistic
    row["global_p"] = None if gt is None else gt.p_value
    row["global_passed"] = None if gt is None else gt.passed
    obs = res.obs_stats
    row["test"] = obs.test
    row["critical_value"] = value_of(obs.critical)
    row["largest_point"] = (res.points[obs.largest] if obs.largest >= 0 and obs.locatable
                            else None)
    row["outliers"] = int(np.count_nonzero(obs.outlier))
    row["locatable"] = obs.locatable
    verdict = res.verdict
    row["verdict"] = verdict["status"]
    row["verdict_point"] = verdict["point"]
    # always the same columns (the CSV header comes from the first record)
    extra = res.extra
    row["snooped"] = " ".join(str(s["point"]) for s in extra.get("snooping") or [])
    row["robust_iterations"] = (extra.get("robust") or {}).get("iterations")
    row["rejected"] = " ".join(str(r["point"]) for r in extra.get("rejected") or [])
    row["condition"] = value_of(res.condition)
    row["max_correlation"] = value_of(res.max_correlation)
    row["angle_unit"] = angle_unit
    row["error"] = None
    return row


def render_adjust(con: Any, res: Any, angle_unit: str = "rad", residuals: bool = True,
                  verbose: bool = False) -> None:
    """Print one result object (or failed model) as rich tables, angles in ``angle_unit``.

    The default report fits 80 columns: the verdict, N/f/m0, the global test, the
    corrections to set with the base-centred elements and their std, and the
    residuals in a readable unit with rms and max |v|.  ``verbose`` adds the
    expert's sections (``roorient.cli.report_verbose``).
    """
    from roorient.record import units_of
    from roorient.result import FailedModel

    title = f"model {show_id(res.model)}"
    if res.source:
        title += f"  ({show_id(res.source)})"
    if isinstance(res, FailedModel):
        con.print(f"[bold red]{title}: FAILED[/]  {show_id(res.error)}")
        return
    units = units_of(res.length_unit, res.weighting, angle_unit)
    con.print(f"[bold]{title}[/]")
    verdict = res.verdict
    style = {"accepted": "green", "not_testable": "yellow"}.get(verdict["status"], "red")
    wrapped(con, f"verdict: [{style}]{verdict['text']}[/]")
    counts = f"  N = {res.n}{_removed(res.extra, res.points)}   f = {res.redundancy}"
    scale = (f"m0 = {m0_text(res.m0, res.length_unit, res.weighting)}"
             + (f"   σ0 = {_sigma0_text(res)} (a priori)"
                if res.sigma0_source == "a priori" else ""))
    if len(counts) + len(scale) + 3 > 80:
        con.print(counts)
        con.print(f"  {scale}")
    else:
        con.print(f"{counts}   {scale}")
    con.print(f"  {global_line(res)}")
    note = res.obs_stats.note(res.points)
    if note:
        wrapped(con, f"[yellow]note:[/] {note}")
    _render_elements(con, res, units, angle_unit)
    if verbose:
        from roorient.cli import report_verbose

        report_verbose.render(con, res, units, angle_unit, residuals)
    elif residuals and res.n:
        _render_residuals(con, res, units)
    _render_blunders(con, res.extra, res.points)
    for w in res.warnings:
        wrapped(con, f"[yellow]warning:[/] {show_id(w)}")
    con.print()


def removed_label(entry: dict[str, Any], kept: tuple[str, ...] | list[str]) -> str:
    """A removed observation (a snooping or robust entry): its point id, with its file
    line when another reading of that point stays in the model (repeated readings,
    ``roorient.readings``)."""
    point = show_id(entry["point"])
    if entry["point"] in kept and entry.get("line") is not None:
        return f"{point} (line {entry['line']})"
    return point


def _removed(extra: dict[str, Any], kept: tuple[str, ...] = ()) -> str:
    """'(P07 removed by snooping)' for the header: the points that are not in N."""
    out = []
    snooped = [removed_label(s, kept) for s in extra.get("snooping") or []]
    if snooped:
        out.append(f"{', '.join(snooped)} removed by snooping")
    elif extra.get("rejected"):
        out.append(", ".join(removed_label(r, kept) for r in extra["rejected"])
                   + " rejected (robust)")
    return f" ({'; '.join(out)})" if out else ""


def _sigma0_text(res: Any) -> str:
    """The a priori σ0: a length in m0's unit with unit weights, else the number alone
    (a ratio with a sigma column, per unit weight with a weight column)."""
    if res.weighting == "unit":
        return m0_text(res.sigma0, res.length_unit, res.weighting, 4)
    return num(res.sigma0, 4)


def m0_text(m0: float | None, unit: str, weighting: str, digits: int = 3) -> str:
    """m0 (or σ0) with its unit: a ratio with a sigma column, the length unit per unit
    weight with a weight column, else a length in the readable unit (µm for mm)."""
    from roorient.verdict import readable_unit

    if m0 is None:
        return "—"
    if weighting == "sigma":
        return f"{num(m0, digits)} (ratio to σ)"
    if weighting == "weight":
        return f"{num(m0, digits)} {unit} per unit weight"
    ru, k = readable_unit(unit)
    return f"{num(m0 * k, digits)} {ru}"


def wrapped(con: Any, text: str, indent: int = 2) -> None:
    """One paragraph, wrapped at 80 columns with a hanging indent (words are never cut;
    ``text`` holds markup tags without spaces).  The plain text is wrapped, then each
    line gets its styles back: a tag takes no column on any line."""
    import textwrap

    from rich.text import Text

    pad = " " * indent
    styled = Text.from_markup(text)
    lines = textwrap.wrap(styled.plain, width=80, initial_indent=pad, subsequent_indent=pad,
                          break_long_words=False, break_on_hyphens=False)
    at = 0
    for line in lines:
        body = line[indent:]
        start = styled.plain.index(body, at)
        at = start + len(body)
        con.print(Text(pad) + styled[start:at], soft_wrap=True)


def global_line(res: Any) -> str:
    """σ0 and the global test, in one line."""
    gt = res.global_test
    if gt:
        rlo, rhi = gt.ratio_interval
        ok = "[green]passed[/]" if gt.passed else "[bold red]FAILED[/]"
        ratio = float(np.sqrt(gt.statistic / gt.dof))
        where = "within" if gt.passed else "outside"  # the acceptance interval of m0/σ0
        return (f"global test {ok}: m0/σ0 = {num(ratio, 3)} {where} "
                f"[{num(rlo, 3)}, {num(rhi, 3)}], p {p_text(gt.p_value)}")
    if res.redundancy == 0:
        return "no global test (f = 0)"
    return "no a priori σ0: no global test (give --sigma0; 1 with a sigma column)"


def _render_elements(con: Any, res: Any, units: dict[str, str], angle_unit: str) -> None:
    """The corrections to set on the projectors, with the base-centred elements
    and their std (rotations about the projection centres); the words are the element
    set's (``roorient.elements``)."""
    from rich.table import Table

    es = res.element_set
    k = factors(angle_unit, es)
    based = pairs(res.base_x, res.base_std, k)
    corr = scaled(res.corrections, k)
    t = Table(title=None, show_edge=False, pad_edge=False)
    t.add_column(es.heading)
    t.add_column("unit")
    t.add_column("set (correction)", justify="right", no_wrap=True)
    t.add_column(es.base_heading, justify="right", no_wrap=True)
    t.add_column("std", justify="right", no_wrap=True)
    for name, c, (value, std) in zip(es.names, corr, based):
        unit = units["angle"] if name in es.angles else units["length"]
        noise = NOISE * max(abs(value or 0.0), std or 0.0)
        label = es.pretty[name] if es.centred else f"{es.pretty[name]} {es.projector[name]}"
        t.add_row(label, unit, clean_num(c, noise), clean_num(value, noise), num(std, 3))
    con.print(f"  {es.corrections_text}")
    con.print(t)


def _render_residuals(con: Any, res: Any, units: dict[str, str]) -> None:
    """Residuals in a readable unit with sigma (or weight), r, the test value and the
    markers; then rms and max |v|."""
    from rich.table import Table

    from roorient.verdict import readable_unit

    ru, kv = readable_unit(units["length"])
    obs = res.obs_stats
    test = "w" if obs.test == "baarda_w" else "τ"
    v = np.asarray(res.v, float) * kv
    noise = NOISE * float(np.max(np.abs(res.py))) * kv if res.n else 0.0
    big = float(np.max(np.abs(v))) if res.n else 0.0
    # fixed decimals: three significant digits for the largest |v|
    dec = max(0, 2 - int(np.floor(np.log10(big)))) if big > noise else 0
    r = Table(show_edge=False, pad_edge=False)
    r.add_column("point", overflow="fold")
    r.add_column(show_id(f"v [{ru}]"), justify="right", no_wrap=True)
    if res.weighting == "sigma":
        r.add_column(show_id(f"σ [{ru}]"), justify="right", no_wrap=True)
        spread = scaled(1.0 / np.sqrt(res.weights), kv)
    elif res.weighting == "weight":
        r.add_column("weight", justify="right", no_wrap=True)
        spread = scaled(res.weights, 1.0)
    else:
        spread = None
    r.add_column("r", justify="right", no_wrap=True)
    crit = value_of(obs.critical)
    r.add_column(test if crit is None else f"{test} (crit {num(crit, 3)})", justify="right",
                 no_wrap=True)
    r.add_column("markers", overflow="fold")
    w = scaled(obs.w, 1.0)
    readings = reading_numbers(res.points)
    for i, point in enumerate(res.points):
        marks = " ".join(obs.markers(i))
        row = [label(show_id(point), readings[i]), fixed(float(v[i]), noise, dec)]
        if spread is not None:
            row.append(num(spread[i], 3))
        row += [f"{obs.r[i]:.2f}", "—" if w[i] is None else f"{w[i]:.2f}",
                f"[bold red]{marks}[/]" if obs.outlier[i] else marks]
        r.add_row(*row)
    con.print(r)
    rms = float(np.sqrt(np.mean(v**2)))
    con.print(f"  rms v = {fixed(rms, noise, dec)} {ru}   max |v| = "
              f"{fixed(big, noise, dec)} {ru}")


def _render_blunders(con: Any, rec: dict[str, Any], kept: tuple[str, ...] = ()) -> None:
    """The snooping and IRLS logs of a result (``AdjustmentResult.extra``)."""
    from rich.table import Table

    snoop = rec.get("snooping")
    if snoop is not None:
        if snoop:
            s = Table(title=None, show_edge=False, pad_edge=False)
            s.add_column("snooping step", justify="right")
            s.add_column("removed point")
            s.add_column("test value", justify="right")
            s.add_column("critical", justify="right")
            s.add_column("m0 before", justify="right")
            s.add_column("m0 after", justify="right")
            for k, step in enumerate(snoop, 1):
                s.add_row(str(k), removed_label(step, kept), num(step["w"], 4),
                          num(step.get("critical"), 4), num(step["m0_before"], 4),
                          num(step["m0_after"], 4))
            con.print(s)
        else:
            con.print("  snooping: nothing removed")
        if rec.get("snooping_stop"):
            con.print(f"  snooping stopped: {rec['snooping_stop']}")
    rob = rec.get("robust")
    if rob:
        tune = ", ".join(f"{k} = {v:g}" for k, v in rob["tuning"].items())
        con.print(
            f"  robust IRLS ({rob['method']}, {tune}): {rob['iterations']} iterations, "
            f"{'converged' if rob['converged'] else 'NOT converged'}; scale "
            f"{num(rob['scale'], 4)} ({rob['scale_source']}); rejected when |u| > "
            f"{num(rob['reject_above'], 4)} or weight 0"
        )
        low = [f"{w['point']}:{w['factor']:.2f}" for w in rob["weights"] if w["factor"] < 1]
        con.print(f"  final weight factors below 1: {', '.join(low) if low else 'none'}")
    rej = rec.get("rejected")
    if rej:
        con.print("  rejected (residual against the final solution): " + ", ".join(
            f"{removed_label(x, kept)} v = {num(x['v'], 4)}" for x in rej))
