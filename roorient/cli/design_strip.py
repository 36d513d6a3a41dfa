"""``roorient design --strip K``: the predicted growth of the std along a strip (a table,
JSON, JSON Lines or CSV) and, with ``--target``, the paper's layout that keeps the end of
the strip within it (``roorient.design.strip_growth``)."""

from __future__ import annotations

from typing import Any

SCHEMA = "roorient/design-strip/1"


def record_schema() -> dict[str, Any]:
    """The JSON Schema of a design --strip record, shipped in the package."""
    import json
    from importlib import resources

    text = resources.files("roorient").joinpath("schemas/design-strip-record.json").read_text(
        "utf-8")
    schema: dict[str, Any] = json.loads(text)
    return schema


def _num(v: Any, digits: int = 4) -> str:
    return "—" if v is None else f"{v:.{digits}g}"


def document(growth: Any, angle_unit: str, target: float | None = None,
             answer: int | None = None, tried: list[Any] | None = None) -> dict[str, Any]:
    from roorient.record import clean
    from roorient.units import angle_factor

    f = angle_factor(angle_unit)
    doc: dict[str, Any] = {"schema": SCHEMA, **growth.to_dict(f, angle_unit)}
    doc["sigma0_meaning"] = "the std of each image coordinate (layout unit)"
    doc["method"] = ("roorient strip's propagation on a noise-free strip of K normal-case "
                     "models of the layout (roorient.design.strip_growth)")
    if target is not None:
        doc["target"] = {"value": target, "of": "max(sX, sY, sZ) of the last projection centre",
                         "n": answer,
                         "tried": [{"n": g.n, "end_error": g.end_error} for g in tried or []]}
    return clean(doc)


def emit(out: Any, doc: dict[str, Any], fmt_name: str) -> None:
    from roorient.cli.output import console, write_data

    if write_data(out, doc, fmt_name, lambda: doc["photos"]):
        return
    from roorient.cli.columns import print_table

    con = console(out)
    u = doc["units"]
    con.print(f"[bold]strip of {doc['models']} models of {doc['layout']}[/] (N = {doc['n']}), "
              f"image std sigma0 = {_num(doc['sigma0'])} {u['length']}")
    con.print(f"  predicted std: lengths in {u['length']} at model scale, angles in "
              f"{u['angle']};")
    con.print("  pts max: the largest std of the points of the model that ends at the photo")
    names = ("photo", "models", "sX", "sY", "sZ", "s(scale)", "sω", "sφ", "sκ",
             "pts max sX", "pts max sY", "pts max sZ")
    rows = [[str(r["photo"]), str(r["models"]),
             *(_num(r[k]) for k in ("sX", "sY", "sZ", "scale_std", "somega", "sphi", "skappa",
                                    "points_sX", "points_sY", "points_sZ"))]
            for r in doc["photos"]]
    print_table(con, [(c, "right") for c in names], rows, keys=2,
                groups=[[2, 3, 4, 5], [6, 7, 8], [9, 10, 11]])
    tg = doc.get("target")
    if tg is not None:
        tried = ", ".join(f"N = {x['n']}: {_num(x['end_error'])}" for x in tg["tried"])
        con.print(f"  end of the strip ({tg['of']}): {tried}")
        if tg["n"] is None:
            con.print(f"  [bold red]no paper layout reaches {_num(tg['value'])}[/]: shorten "
                      "the strip or measure more precisely")
        else:
            con.print(f"  N = {tg['n']} points per model keep the end of a strip of "
                      f"{doc['models']} models within {_num(tg['value'])}")
