"""The sweep's pictures: the figures of merit against every varied key, the Pareto view
(straightness vs stroke vs size), each as SVG and PNG in ``sweep/plots/``, and ``summary.html``
(the pictures, the Pareto front and every variant with its pass/fail columns, on one page that
reads on a phone).

Knows the table's rows (:func:`cadgen.sweeps.table.table_rows`; summary.md is rewritten
through :func:`cadgen.sweeps.table.summary_text` to link the plots) and the Pareto order: a
passing variant is on the front when no other passing variant is at least as straight (zone
width), as long (stroke) and as small (``envelope_mm``, the parts' swept envelope; ``size_mm``,
the skeleton, where a row has no envelope) and better in one of them. The figures of merit
plotted and ranked are chosen by ``--merits`` (:func:`parse_merits`; default all). Imports the
ground floor (fileio), numpy and matplotlib (Agg, imported when plotting). Outputs are
byte-identical for the same rows and versions (no dates; fixed SVG ids).
"""
from __future__ import annotations

import html
import io
import math
from pathlib import Path

import numpy as np

from ..fileio import atomic_write

__all__ = ["MERITS", "MERIT_NAMES", "LARGER_IS_BETTER", "parse_merits", "merits_present", "pareto_front", "plot_merits", "plot_pareto", "write_plots",
           "summary_html", "add_to_sweep"]

#: figures of merit the plots show when the table has them: column, axis label, log axis
MERITS = [
    ("zone_width_mm", "straightness, minimum zone (mm)", True),
    ("stroke_mm", "stroke (mm)", False),
    ("zone_per_stroke", "zone width / stroke", True),
    ("size_mm", "size: skeleton extent (mm)", False),
    ("envelope_mm", "size: swept envelope of the parts (mm)", False),
    ("transmission_min_deg", "least transmission angle (deg)", False),
    ("mass_g", "mass (g)", False),
    ("min_clearance_mm", "least clearance (mm)", False),
]
#: the names ``--merits`` takes (the table's columns and the derived ``zone_per_stroke``)
MERIT_NAMES = tuple(m[0] for m in MERITS)
#: merits ranked largest first (the rest smallest first)
LARGER_IS_BETTER = ("stroke_mm", "transmission_min_deg", "min_clearance_mm")
#: above this many points a scatter is embedded in the SVG as an image (a vector file of
#: thousands of markers is slow to write and to open); axes, text and the front stay vectors
RASTER_ABOVE = 1000
#: rows shown in each table of summary.html (the rest are in sweep.csv)
PAGE_ROWS = 300
#: marker per status: passing filled, failing a check as a cross, error not plotted
STYLE = {"ok": dict(marker="o", color="#1a7f37", label="pass"),
         "fail": dict(marker="x", color="#c62828", label="fails a check")}


def value(r: dict, col: str):
    """A row's value of a merit column (``zone_per_stroke`` derived), None when missing."""
    if col == "zone_per_stroke":
        z, s = r.get("zone_width_mm"), r.get("stroke_mm")
        return z / s if z is not None and s else None
    v = r.get(col)
    return None if v is None or (isinstance(v, float) and not math.isfinite(v)) else v


def parse_merits(merits) -> tuple[str, ...] | None:
    """The chosen figures of merit (``"a,b"`` or a list of names, in the order given), or None
    (the default: every merit the table has, the three rankings). An unknown name is refused
    naming ``--merits`` with the near names."""
    import difflib

    from ..errors import DesignError
    if merits is None:
        return None
    names = [m.strip() for m in merits.split(",")] if isinstance(merits, str) else list(merits)
    names = [n for n in names if n]
    if not names:
        raise DesignError("--merits", "names no figure of merit (known: "
                          + ", ".join(MERIT_NAMES) + ")")
    for n in names:
        if n not in MERIT_NAMES:
            close = difflib.get_close_matches(str(n), MERIT_NAMES, n=3, cutoff=0.5)
            raise DesignError("--merits", f"unknown figure of merit {n!r}"
                              + ("; did you mean " + " or ".join(repr(c) for c in close) + "?"
                                 if close else "") + " (known: " + ", ".join(MERIT_NAMES) + ")")
    return tuple(dict.fromkeys(names))


def merits_present(rows: list[dict], merits=None) -> list[tuple]:
    """The merits to show: the chosen ones (in their order) or every one, where any row has a
    value."""
    pool = MERITS if merits is None else [next(m for m in MERITS if m[0] == n) for n in merits]
    return [m for m in pool if any(value(r, m[0]) is not None for r in rows)]


def size_column(rows) -> str:
    """The Pareto view's size: the parts' swept envelope (``envelope_mm``) where every row that
    has a straightness has one, else the skeleton's extent (``size_mm``: a Cardan variant, or
    records of an older cadgen)."""
    rr = [r for r in rows if value(r, "zone_width_mm") is not None]
    return "envelope_mm" if rr and all(value(r, "envelope_mm") is not None for r in rr) else "size_mm"


SIZE_LABEL = {"envelope_mm": "size: swept envelope of the parts (mm)",
              "size_mm": "size: skeleton extent (mm)"}


def pareto_front(rows: list[dict], *, with_size: bool = True) -> list[int]:
    """Indices (into ``rows``) of the passing variants no other passing variant dominates in
    (zone width min, stroke max, size min); on the first two only when ``with_size`` is False
    or a variant has no size. Exact: the candidates in lexicographic order of their objectives,
    each compared with the front so far (a point can only be dominated by one before it in that
    order, and whatever dominates it, a front member does too), in a compiled loop: about
    n x front comparisons instead of the n^2 of numpy blocks, which took 5 s per call at 10,000
    variants (a Hoeken family's front holds thousands of them)."""
    cand = [i for i, r in enumerate(rows) if r.get("passed") and value(r, "zone_width_mm") is not None
            and value(r, "stroke_mm") is not None]
    if not cand:
        return []
    sc = size_column([rows[i] for i in cand])
    has_size = with_size and all(value(rows[i], sc) is not None for i in cand)
    obj = np.array([[rows[i]["zone_width_mm"], -rows[i]["stroke_mm"]]
                    + ([rows[i][sc]] if has_size else []) for i in cand], float).reshape(len(cand), -1)
    order = np.lexsort(obj.T[::-1])
    keep = _front_of_sorted(np.ascontiguousarray(obj[order]))
    return sorted(cand[k] for k in order[keep])


def _front_of_sorted(obj: np.ndarray) -> np.ndarray:
    from numba import njit

    global _front_kernel
    if _front_kernel is None:
        @njit(cache=True)
        def kernel(P):
            n, k = P.shape
            F = np.empty((n, k))
            keep = np.zeros(n, np.bool_)
            m = 0
            for i in range(n):
                dominated = False
                for j in range(m):
                    le, lt = True, False
                    for c in range(k):
                        if F[j, c] > P[i, c]:
                            le = False
                            break
                        if F[j, c] < P[i, c]:
                            lt = True
                    if le and lt:
                        dominated = True
                        break
                if not dominated:
                    F[m] = P[i]
                    m += 1
                    keep[i] = True
            return keep
        _front_kernel = kernel
    return _front_kernel(obj)


_front_kernel = None


def _plt():
    import matplotlib
    matplotlib.use("Agg", force=True)
    import matplotlib.pyplot as plt
    matplotlib.rcParams["svg.hashsalt"] = "cadgen-sweep"
    matplotlib.rcParams["svg.fonttype"] = "none"
    return plt


def _save(plt, fig, base: Path) -> dict[str, Path]:
    out = {}
    for ext in ("svg", "png"):
        buf = io.BytesIO()
        fig.savefig(buf, format=ext, dpi=110, metadata={"Date": None} if ext == "svg" else {"Software": None})
        path = base.with_suffix("." + ext)
        atomic_write(path, buf.getvalue())
        out[ext] = path
    plt.close(fig)
    return out


def plot_merits(rows: list[dict], keys: list[str], base: Path, name: str,
                merits=None) -> dict[str, Path]:
    """One panel per (figure of merit, varied key): every variant's value against the key,
    passing and failing variants marked apart; ``merits``: the chosen ones (default all)."""
    plt = _plt()
    ms = merits_present(rows, merits)
    nr, nc = max(1, len(ms)), max(1, len(keys))
    fig, axes = plt.subplots(nr, nc, figsize=(3.4 * nc + 0.6, 2.5 * nr + 0.6), squeeze=False)
    for i, (col, label, log) in enumerate(ms):
        for j, key in enumerate(keys):
            ax = axes[i][j]
            for st, sty in STYLE.items():
                pts = [(r[key], value(r, col)) for r in rows if r.get("status") == st
                       and r.get(key) is not None and value(r, col) is not None
                       and (not log or value(r, col) > 0)]
                if pts:
                    x, y = zip(*pts)
                    ax.plot(x, y, ls="none", marker=sty["marker"], ms=3.8 if len(x) < 500 else 2.0,
                            color=sty["color"], label=sty["label"], mew=1.0 if len(x) < 500 else 0.5,
                            rasterized=len(x) > RASTER_ABOVE)
            if log:
                ax.set_yscale("log")
            ax.grid(True, which="both", lw=0.3)
            if i == nr - 1:
                ax.set_xlabel(key)
            if j == 0:
                ax.set_ylabel(label, fontsize=8)
            ax.tick_params(labelsize=7)
    n_err = sum(1 for r in rows if r.get("status") == "error")
    n_pend = sum(1 for r in rows if r.get("status") == "pending")
    h, lab = axes[0][0].get_legend_handles_labels()
    if h:
        axes[0][0].legend(h, lab, fontsize=7)
    fig.suptitle(f"Sweep of {name}: figures of merit against the varied keys"
                 + (f" ({n_err} errors" + (f", {n_pend} pending" if n_pend else "") + " not plotted)"
                    if n_err or n_pend else ""), fontsize=10)
    fig.tight_layout()
    return _save(plt, fig, base)


def plot_pareto(rows: list[dict], base: Path, name: str) -> dict[str, Path]:
    """Straightness against stroke, coloured by size: every variant, the passing Pareto front
    (straighter, longer, smaller) ringed and, in zone-stroke order, joined."""
    plt = _plt()
    fig, ax = plt.subplots(figsize=(7.2, 5.0))
    ok = [r for r in rows if r.get("status") in ("ok", "fail") and value(r, "zone_width_mm") is not None
          and value(r, "stroke_mm") is not None and r["zone_width_mm"] > 0]
    scol = size_column(ok)
    sizes = [value(r, scol) for r in ok]
    have_size = ok and all(s is not None for s in sizes)
    sc = None
    for st, sty in STYLE.items():
        rr = [r for r in ok if r["status"] == st]
        if not rr:
            continue
        x = [r["stroke_mm"] for r in rr]
        y = [r["zone_width_mm"] for r in rr]
        kw = dict(s=20 if st == "ok" else 26, marker=sty["marker"], label=sty["label"], linewidths=1.0,
                  rasterized=len(rr) > RASTER_ABOVE)
        if have_size:
            sc = ax.scatter(x, y, c=[r[scol] for r in rr], cmap="viridis",
                            vmin=min(sizes), vmax=max(sizes), **kw)
        else:
            ax.scatter(x, y, color=sty["color"], **kw)
    front = [rows[i] for i in pareto_front(rows)]
    if front:
        fr = sorted(front, key=lambda r: (r["stroke_mm"], r["zone_width_mm"]))
        ax.scatter([r["stroke_mm"] for r in fr], [r["zone_width_mm"] for r in fr], s=90,
                   facecolors="none", edgecolors="#111", linewidths=1.2,
                   label=f"Pareto front ({len(fr)}: straighter, longer" + (", smaller)" if have_size else ")"))
    f2 = sorted((rows[i] for i in pareto_front(rows, with_size=False)), key=lambda r: r["stroke_mm"])
    if len(f2) > 1:
        ax.step([r["stroke_mm"] for r in f2], [r["zone_width_mm"] for r in f2], where="post",
                color="#111", lw=0.8, ls="--", label=f"front of straightness vs stroke alone ({len(f2)})")
    if sc is not None:
        fig.colorbar(sc, ax=ax, label=SIZE_LABEL[scol])
    ax.set_yscale("log")
    ax.set_xlabel("stroke (mm)")
    ax.set_ylabel("straightness, minimum zone (mm)")
    ax.grid(True, which="both", lw=0.3)
    ax.set_title(f"Sweep of {name}: straightness vs stroke vs size", fontsize=10)
    if ok:
        ax.legend(fontsize=7)
    fig.tight_layout()
    return _save(plt, fig, base)


def write_plots(sweep_dir: Path, name: str, rows: list[dict], keys: list[str],
                merits=None) -> dict[str, Path]:
    """``plots/merits.{svg,png}``, ``plots/pareto.{svg,png}`` (when any row has a value) and
    ``summary.html``; returns {label: path}."""
    files: dict[str, Path] = {}
    d = Path(sweep_dir) / "plots"
    if any(value(r, "zone_width_mm") is not None for r in rows):
        d.mkdir(parents=True, exist_ok=True)
        for ext, p in plot_merits(rows, keys, d / "merits", name, merits).items():
            files[f"merits_{ext}"] = p
        for ext, p in plot_pareto(rows, d / "pareto", name).items():
            files[f"pareto_{ext}"] = p
    page = Path(sweep_dir) / "summary.html"
    atomic_write(page, summary_html(name, rows, keys, plots="merits_svg" in files, merits=merits))
    files["html"] = page
    return files


def add_to_sweep(sweep_dir: Path, name: str, rows: list[dict], varies, steps, top: int,
                 files: dict, merits=None) -> str | None:
    """After a sweep's table is written: :func:`write_plots`, then summary.md again with its
    links to them. Adds the paths to ``files`` (``plot_<label>``); returns the new summary
    text (None when there was nothing to plot and summary.md stands as it was)."""
    from .table import summary_text
    pf = write_plots(sweep_dir, name, rows, [v.key for v in varies], merits)
    files.update({f"plot_{k}": p for k, p in pf.items()})
    if "merits_svg" not in pf:
        return None
    summary = summary_text(name, rows, varies, steps, top, plots=True, merits=merits)
    atomic_write(Path(sweep_dir) / "summary.md", summary)
    return summary


# ----------------------------------------------------------------------------- the page
CSS = ("body{margin:0;font:14px/1.45 system-ui,sans-serif;color:#1d232b;background:#f6f7f9}"
       "main{max-width:1400px;margin:0 auto;padding:12px 16px 32px}h1{font-size:21px}"
       "img{max-width:100%;height:auto;background:#fff;border:1px solid #d9dde3;border-radius:6px}"
       ".tw{max-width:100%;overflow-x:auto}table{border-collapse:collapse;background:#fff;font-size:13px}"
       "td,th{border:1px solid #d9dde3;padding:3px 7px;text-align:right;white-space:nowrap}"
       "th{background:#f0f2f5}td.t{text-align:left}.pass{color:#1a7f37;font-weight:600}"
       ".fail{color:#c62828;font-weight:600}.err{color:#8a5a00;font-weight:600}.pf{font-weight:600}"
       "@media (max-width:800px){main{padding:8px}td,th{padding:2px 4px}}")


def _f(x, nd=5) -> str:
    if x is None:
        return "&ndash;"
    if isinstance(x, bool):
        return "yes" if x else "no"
    if isinstance(x, float):
        return f"{x:.{nd}g}"
    return html.escape(str(x))


def summary_html(name: str, rows: list[dict], keys: list[str], *, plots: bool = True,
                 merits=None) -> str:
    """The sweep as one page: counts, the two pictures, the Pareto front, then every variant
    (best straightness first among the passing, then the rest in plan order) with its
    pass / fail columns."""
    by = {s: sum(1 for r in rows if r.get("status") == s) for s in ("ok", "fail", "error", "pending")}
    front = set(pareto_front(rows))
    cols = keys + [c for c, _, _ in merits_present(rows, merits)]
    order = sorted(range(len(rows)), key=lambda i: (not rows[i].get("passed"),
                                                     value(rows[i], "zone_width_mm") or math.inf, i))
    head = ("<tr><th>variant</th><th>status</th><th>check</th><th>Pareto</th>"
            + "".join(f"<th>{html.escape(c)}</th>" for c in cols) + "<th>error</th></tr>")

    def row(i):
        r = rows[i]
        st = r.get("status")
        cls = {"ok": "pass", "fail": "fail", "error": "err"}.get(st, "")
        chk = r.get("check_passed")
        return (f'<tr><td class=t>{html.escape(str(r.get("variant")))}</td><td class="t {cls}">'
                f'{"pass" if st == "ok" else html.escape(str(st))}</td>'
                f'<td class="t {"" if chk is None else ("pass" if chk else "fail")}">'
                f'{"&ndash;" if chk is None else ("pass" if chk else "FAIL")}</td>'
                f'<td class="t pf">{"front" if i in front else ""}</td>'
                + "".join(f"<td>{_f(value(r, c) if c not in keys else r.get(c))}</td>" for c in cols)
                + f'<td class=t>{html.escape(str(r.get("error") or ""))[:200]}</td></tr>')

    body = [f"<h1>Sweep of {html.escape(name)}</h1>",
            f"<p>{len(rows)} variants: <span class=pass>{by['ok']} pass</span>, <span class=fail>"
            f"{by['fail']} fail a check</span>, <span class=err>{by['error']} error</span>"
            + (f", {by['pending']} not run yet" if by["pending"] else "") + ".</p>"]
    if plots:
        body += ['<h2>Figures of merit against the varied keys</h2>',
                 '<img src="plots/merits.svg" alt="figures of merit against the varied keys">',
                 '<h2>Straightness vs stroke vs size</h2>',
                 '<img src="plots/pareto.svg" alt="Pareto view: straightness against stroke, coloured by size">']
    fr = [i for i in order if i in front]

    def more(n):
        return (f"<p>The first {PAGE_ROWS} of {n} rows; every row is in sweep.csv.</p>"
                if n > PAGE_ROWS else "")
    body += [f"<h2>Pareto front ({len(front)} passing variants)</h2>", more(len(fr)),
             f'<div class=tw><table id="front">{head}{"".join(row(i) for i in fr[:PAGE_ROWS])}</table></div>',
             "<h2>Every variant</h2>", more(len(order)),
             f'<div class=tw><table id="all">{head}{"".join(row(i) for i in order[:PAGE_ROWS])}</table></div>']
    return ("<!DOCTYPE html><html lang=en><head><meta charset=utf-8>"
            "<meta name=viewport content=\"width=device-width,initial-scale=1\">"
            f"<title>Sweep of {html.escape(name)}</title><style>{CSS}</style></head><body><main>"
            + "".join(body) + "</main></body></html>\n")
