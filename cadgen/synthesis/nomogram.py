"""Construction tables (nomograms) the source paper left as future work, and the way back from a
point read off a chart to a design file.

Charts (each written as ``<chart>.csv`` + ``.svg`` + ``.png`` into one directory, atomically):

``rau``           Rau's four-bar (:func:`cadgen.synthesis.rau.rau`): minimum-zone straightness / stroke
                  of its tracer path against e / r (r = planet pitch radius) and the crank span
                  from the design pose, for both ellipse vertices. The tracer is the one
                  ``rau()`` picks (best of 360 pitch-circle points for that span).
``hoeken``        The Hoeken family (crank 1, walker = coupler, tracer on AB extended with
                  AP = 2 coupler, window centred on crank 180 deg): straightness / stroke and the
                  transmission angle over the window against ground / crank and coupler / crank.
``euler-savary``  Euler-Savary for a constant turning circle of unit diameter (d_w = 1, as the
                  small Cardan circle has at every pose): curvature-centre distance r0 against
                  coupler-point distance r along pole rays at angles psi from the pole tangent,
                  1/r - 1/r0 = 1/sin(psi). Any pose scales onto it by d_w.

Every cell of ``rau`` and ``hoeken`` is measured the way ``cadgen analyze`` measures a design
(minimum zone over ``samples`` = 1441 evenly spaced crank angles of the motion interval), so a
design made from a grid point by :func:`synth_from_nomogram` re-analyses to the CSV value.
matplotlib is imported lazily (Agg backend). Millimetres and degrees in files, radians inside.
May import the methods (:mod:`.rau`, :mod:`.kernels`), the spec side (:mod:`.spec`,
:mod:`.output`, :mod:`.run`), :mod:`cadgen.kinematics`, :mod:`cadgen.design` and the ground
floor; no CAD.
"""
from __future__ import annotations

import csv
import io
import math
import os
import shutil
import tempfile
from pathlib import Path

import numpy as np

from ..design import integer, one_of, parse_value, positive, string
from ..design.values import unknown_key
from ..errors import DesignError
from ..kinematics.straightness import minimum_zone
from .kernels import batch_pose, window_cos_mu
from .output import Outcome, design_data, header_lines, verify_design
from .rau import rau
from .run import synthesize
from .spec import spec_from_dict

CHARTS = ("rau", "hoeken", "euler-savary")
SAMPLES = 1441          # = the synth specs' default output_samples (motion.samples of a design)

RAU_E_RATIOS = (0.1, 0.25, 0.4, 0.55, 0.7, 0.85, 1.5, 2.0, 3.0)
RAU_SPANS_DEG = (10.0, 20.0, 30.0, 40.0, 50.0, 60.0, 80.0)
HOEKEN_GROUND = tuple(np.round(np.linspace(1.5, 4.0, 26), 6))
HOEKEN_COUPLER = tuple(np.round(np.linspace(2.0, 5.0, 25), 6))
ES_PSI_DEG = (15.0, 30.0, 45.0, 60.0, 75.0, 90.0)
ES_R = tuple(np.round(np.linspace(-2.0, 2.0, 161), 6))


# =============================================================================== cells
def _zone_ratio(X) -> tuple[float, float, float]:
    """(width / stroke, width, stroke) of a sampled path (complex), minimum zone."""
    if not np.all(np.isfinite(X)):
        return math.nan, math.nan, math.nan
    z = minimum_zone(np.c_[X.real, X.imag])
    return (z.width / z.stroke if z.stroke > 0 else math.nan), z.width, z.stroke


def rau_cell(e_over_r: float, span_deg: float, vertex: str, samples: int = SAMPLES) -> dict:
    """One Rau cell (ring radius R = 2, r = 1: lengths in planet radii). nan where the span
    passes the branch limit. Keys: straightness_per_stroke_percent, zone_over_r, stroke_over_r,
    branch_limit_deg, tracer_angle_deg."""
    out = {"vertex": vertex, "e_over_r": e_over_r, "span_deg": span_deg}
    try:
        r = rau(ring_radius=2.0, e=float(e_over_r), vertex=vertex, span=math.radians(span_deg))
    except ValueError:
        out.update(straightness_per_stroke_percent=math.nan, zone_over_r=math.nan,
                   stroke_over_r=math.nan, branch_limit_deg=math.nan, tracer_angle_deg=math.nan)
        return out
    th = np.linspace(r.start, r.end, samples)
    ratio, w, s = _zone_ratio(r.fourbar().tracer_path(th))
    out.update(straightness_per_stroke_percent=100 * ratio, zone_over_r=w, stroke_over_r=s,
               branch_limit_deg=math.degrees(r.branch_limit),
               tracer_angle_deg=math.degrees(r.tracer_angle))
    return out


def hoeken_cells(ground, coupler, window_deg: float, samples: int = SAMPLES) -> list[dict]:
    """Hoeken-family cells for every (ground, coupler) pair (crank 1), one batch of poses."""
    g = np.asarray(ground, dtype=float)[:, None]
    b = np.asarray(coupler, dtype=float)[:, None]
    t0, t1 = math.radians(180.0 - window_deg / 2), math.radians(180.0 + window_deg / 2)
    th = np.linspace(t0, t1, samples)
    A, e, ok = batch_pose(1.0, b, b, g, th[None, :] + 0 * b, 1)
    X = A + 2 * b * e
    cm = window_cos_mu(1.0, b, b, g, th[None, :] + 0 * b)
    out = []
    for k in range(len(g)):
        row = {"window_deg": window_deg, "ground_over_crank": float(g[k, 0]),
               "coupler_over_crank": float(b[k, 0])}
        if ok[k].all() and np.max(np.abs(cm[k])) < 1 - 1e-9:
            ratio, w, s = _zone_ratio(X[k])
            mu = np.degrees(np.arccos(cm[k]))
            row.update(straightness_per_stroke_percent=100 * ratio, stroke_over_crank=s,
                       mu_min_deg=float(mu.min()), mu_max_deg=float(mu.max()))
        else:      # unassembled somewhere in the window, or a toggle inside it
            row.update(straightness_per_stroke_percent=math.nan, stroke_over_crank=math.nan,
                       mu_min_deg=math.nan, mu_max_deg=math.nan)
        out.append(row)
    return out


def euler_savary_r0(psi_deg, r):
    """Curvature-centre distance r0 (units of d_w) of the coupler point at signed distance r on
    the pole ray at psi from the pole tangent, for d_w = 1: 1/r0 = 1/r - 1/sin(psi). nan at the
    pole (r = 0) and on the inflection circle (r = sin psi: r0 at infinity)."""
    psi = np.radians(np.asarray(psi_deg, dtype=float))
    r = np.asarray(r, dtype=float)
    with np.errstate(divide="ignore", invalid="ignore"):
        inv = 1.0 / r - 1.0 / np.sin(psi)
        r0 = 1.0 / inv
    return np.where((r != 0) & (np.abs(inv) > 1e-12), r0, np.nan)


# =============================================================================== tables
def rau_table(e_ratios=RAU_E_RATIOS, spans_deg=RAU_SPANS_DEG) -> list[dict]:
    return [rau_cell(er, sp, v) for v in ("major", "minor") for er in e_ratios for sp in spans_deg]


def hoeken_table(window_deg: float, ground=HOEKEN_GROUND, coupler=HOEKEN_COUPLER) -> list[dict]:
    G, B = np.meshgrid(np.asarray(ground), np.asarray(coupler), indexing="ij")
    return hoeken_cells(G.ravel(), B.ravel(), window_deg)


def euler_savary_table(psi_deg=ES_PSI_DEG, r=ES_R) -> list[dict]:
    rows = []
    for p in psi_deg:
        r0 = euler_savary_r0(p, np.asarray(r))
        for ri, r0i in zip(r, r0):
            rows.append({"psi_deg": float(p), "r_over_dw": float(ri), "r0_over_dw": float(r0i)})
    return rows


def _csv_text(rows: list[dict]) -> str:
    buf = io.StringIO()
    w = csv.DictWriter(buf, fieldnames=list(rows[0].keys()), lineterminator="\n")
    w.writeheader()
    for r in rows:
        w.writerow({k: (repr(float(v)) if isinstance(v, (float, np.floating)) else v)
                    for k, v in r.items()})
    return buf.getvalue()


def read_csv(path) -> list[dict]:
    """Rows of a chart CSV, numbers as floats (nan kept)."""
    out = []
    with open(path, newline="", encoding="utf-8") as fh:
        for r in csv.DictReader(fh):
            row = {}
            for k, v in r.items():
                try:
                    row[k] = float(v)
                except ValueError:
                    row[k] = v
            out.append(row)
    return out


# =============================================================================== plots
def _figure(ncols=1):
    import matplotlib
    matplotlib.use("Agg", force=True)
    import matplotlib.pyplot as plt
    fig, axes = plt.subplots(1, ncols, figsize=(6.2 * ncols, 4.8), squeeze=False)
    return plt, fig, axes[0]


def _plot_rau(rows, path_base: Path):
    plt, fig, axes = _figure(2)
    for ax, vertex in zip(axes, ("major", "minor")):
        ers = sorted({r["e_over_r"] for r in rows if r["vertex"] == vertex})
        for er in ers:
            rr = [r for r in rows if r["vertex"] == vertex and r["e_over_r"] == er]
            x = np.array([r["span_deg"] for r in rr])
            y = np.array([r["straightness_per_stroke_percent"] for r in rr])
            m = np.isfinite(y) & (y > 0)
            if m.any():
                ax.semilogy(x[m], y[m], "o-", ms=3, label=f"e/r = {er:g}")
        ax.set_title(f"Rau's four-bar, {vertex} vertex")
        ax.set_xlabel("crank span from the design pose (deg)")
        ax.set_ylabel("minimum-zone straightness / stroke (%)")
        ax.grid(True, which="both", lw=0.3)
        ax.legend(fontsize=7)
    return plt, fig


def _plot_hoeken(rows, window_deg, path_base: Path):
    plt, fig, axes = _figure(2)
    g = np.array(sorted({r["ground_over_crank"] for r in rows}))
    b = np.array(sorted({r["coupler_over_crank"] for r in rows}))
    S = np.full((len(g), len(b)), np.nan)
    M = np.full((len(g), len(b)), np.nan)
    gi = {v: i for i, v in enumerate(g)}
    bi = {v: i for i, v in enumerate(b)}
    for r in rows:
        i, j = gi[r["ground_over_crank"]], bi[r["coupler_over_crank"]]
        S[i, j] = r["straightness_per_stroke_percent"]
        M[i, j] = min(r["mu_min_deg"], 180.0 - r["mu_max_deg"])
    with np.errstate(divide="ignore", invalid="ignore"):
        L = np.log10(np.where(S > 0, S, np.nan))
    c0 = axes[0].contourf(b, g, L, levels=20, cmap="viridis")
    fig.colorbar(c0, ax=axes[0], label="log10(straightness / stroke, %)")
    c1 = axes[1].contourf(b, g, M, levels=np.arange(0, 95, 5), cmap="magma")
    fig.colorbar(c1, ax=axes[1], label="worst transmission angle (deg)")
    for ax, t in zip(axes, ("straightness / stroke", "transmission angle over the window")):
        ax.set_xlabel("coupler / crank (= walker / crank)")
        ax.set_ylabel("ground / crank")
        ax.set_title(f"Hoeken family, {window_deg:g} deg window: {t}", fontsize=9)
        ax.grid(True, lw=0.3)
    return plt, fig


def _plot_es(rows, path_base: Path):
    plt, fig, axes = _figure(1)
    ax = axes[0]
    for p in sorted({r["psi_deg"] for r in rows}):
        rr = [r for r in rows if r["psi_deg"] == p]
        x = np.array([r["r_over_dw"] for r in rr])
        y = np.array([r["r0_over_dw"] for r in rr])
        y = np.where(np.abs(y) <= 6, y, np.nan)        # break the curve at the asymptote
        ax.plot(x, y, label=f"psi = {p:g} deg")
    ax.set_ylim(-6, 6)
    ax.axhline(0, color="k", lw=0.5)
    ax.axvline(0, color="k", lw=0.5)
    ax.set_xlabel("coupler-point distance from the pole r / d_w (signed)")
    ax.set_ylabel("curvature-centre distance r0 / d_w (signed)")
    ax.set_title("Euler-Savary construction table, constant turning circle d_w = 1\n"
                 "1/r - 1/r0 = 1/(d_w sin psi), psi from the pole tangent", fontsize=9)
    ax.grid(True, lw=0.3)
    ax.legend(fontsize=7)
    return plt, fig


# =============================================================================== writing
def _write_dir_atomic(out_dir: Path, files: dict[str, bytes]) -> list[Path]:
    """Write files into a temporary directory beside ``out_dir``, then rename: the whole
    directory when it does not exist yet, else each file (os.replace) into it."""
    out_dir = Path(out_dir)
    parent = out_dir.resolve().parent
    parent.mkdir(parents=True, exist_ok=True)
    tmp = Path(tempfile.mkdtemp(dir=parent, prefix=f".{out_dir.name}.", suffix=".tmp"))
    try:
        for name, data in files.items():
            (tmp / name).write_bytes(data)
        if not out_dir.exists():
            umask = os.umask(0)
            os.umask(umask)
            os.chmod(tmp, 0o777 & ~umask)        # mkdtemp makes 0700
            os.rename(tmp, out_dir)
        else:
            for name in files:
                os.replace(tmp / name, out_dir / name)
            shutil.rmtree(tmp, ignore_errors=True)
    except BaseException:
        shutil.rmtree(tmp, ignore_errors=True)
        raise
    return [out_dir / n for n in files]


def make_chart(chart: str, out_dir, *, window_deg: float = 140.0) -> dict:
    """Compute chart ``chart``, write its CSV, SVG and PNG into ``out_dir``; returns
    {files, rows}. DesignError on a bad chart name or window."""
    if chart not in CHARTS:
        raise DesignError("chart", f"must be one of {', '.join(CHARTS)}, got {chart!r}")
    base = chart.replace("-", "_")
    if chart == "rau":
        rows = rau_table()
        plt, fig = _plot_rau(rows, Path(out_dir))
    elif chart == "hoeken":
        if not (isinstance(window_deg, (int, float)) and 0 < window_deg < 360):
            raise DesignError("--window", f"must be in (0, 360) deg, got {window_deg}")
        rows = hoeken_table(float(window_deg))
        plt, fig = _plot_hoeken(rows, float(window_deg), Path(out_dir))
        base = f"hoeken_{float(window_deg):g}"
    else:
        rows = euler_savary_table()
        plt, fig = _plot_es(rows, Path(out_dir))
    fig.tight_layout()
    files = {f"{base}.csv": _csv_text(rows).encode("utf-8")}
    for ext in ("svg", "png"):
        buf = io.BytesIO()
        fig.savefig(buf, format=ext, dpi=120, metadata={"Date": None} if ext == "svg" else None)
        files[f"{base}.{ext}"] = buf.getvalue()
    plt.close(fig)
    return {"files": _write_dir_atomic(Path(out_dir), files), "rows": rows}


# =============================================================================== back to a design
RAU_KEYS = {"e_over_r", "span_deg", "vertex", "R", "ring_teeth", "module", "name"}
HOEKEN_KEYS = {"ground_over_crank", "coupler_over_crank", "window_deg", "crank", "stroke", "name"}


def parse_pairs(pairs: list[str]) -> dict:
    out = {}
    for p in pairs:
        k, sep, v = p.partition("=")
        if not sep or not k:
            raise DesignError("--from-nomogram", f"expected KEY=VALUE, got {p!r}")
        out[k.strip()] = parse_value(v.strip())
    return out


def synth_from_nomogram(chart: str, pairs: list[str], *, output_samples: int = SAMPLES):
    """A point read off a chart (``KEY=VALUE`` strings) -> a verified synthesis Outcome.

    rau:    e_over_r, span_deg, vertex (major|minor), R (ring pitch radius mm) or ring_teeth +
            module; optional name.
    hoeken: ground_over_crank, coupler_over_crank, window_deg, crank (mm) or stroke (mm);
            optional name.
    The figures carry ``nomogram.chart_value_percent``: the chart's cell value for this point.
    """
    kv = parse_pairs(pairs)
    k = f"--from-nomogram {chart}"
    if chart not in ("rau", "hoeken"):
        raise DesignError("--from-nomogram", f"chart must be rau or hoeken, got {chart!r}")
    allowed = RAU_KEYS if chart == "rau" else HOEKEN_KEYS
    for key in kv:
        if key not in allowed:
            raise DesignError(f"{k}.{key}", unknown_key(key, allowed)
                              + f" (allowed: {', '.join(sorted(allowed))})")
    if chart == "rau":
        for req in ("e_over_r", "span_deg"):
            if req not in kv:
                raise DesignError(f"{k}.{req}", "is required")
        er = positive(f"{k}.e_over_r", kv["e_over_r"])
        if abs(er - 1.0) < 1e-9:
            raise DesignError(f"{k}.e_over_r", "e / r = 1 is the exact Cardan line: no Rau four-bar")
        span = positive(f"{k}.span_deg", kv["span_deg"])
        vertex = one_of("major", "minor")(f"{k}.vertex", kv.get("vertex", "major"))
        rau_t = {"e_ratio": er, "span_deg": span, "vertex": vertex}
        if "R" in kv:
            if "ring_teeth" in kv or "module" in kv:
                raise DesignError(f"{k}.R", "give R or ring_teeth + module, not both")
            rau_t["ring_radius"] = positive(f"{k}.R", kv["R"])
        elif "ring_teeth" in kv and "module" in kv:
            rau_t["ring_teeth"] = integer(f"{k}.ring_teeth", kv["ring_teeth"])
            rau_t["module"] = positive(f"{k}.module", kv["module"])
        else:
            raise DesignError(f"{k}.R", "is required (ring pitch radius, mm; or ring_teeth + module)")
        name = string(f"{k}.name", kv.get("name", "rau_nomogram"))
        data = {"schema": 1, "name": name,
                "description": f"Rau's four-bar read off the rau nomogram: e/r {er:g}, span "
                               f"{span:g} deg, {vertex} vertex",
                "synthesis": {"method": "rau", "output_samples": output_samples, "rau": rau_t}}
        spec = spec_from_dict(data, source=None)
        try:
            out = synthesize(spec)
        except DesignError as exc:
            if "branch limit" in str(exc):
                raise DesignError(f"{k}.span_deg", exc.message) from None
            raise
        cell = rau_cell(er, span, vertex, samples=output_samples)
        out.figures["nomogram"] = {"chart": "rau", "point": {"e_over_r": er, "span_deg": span,
                                                             "vertex": vertex},
                                   "chart_value_percent": cell["straightness_per_stroke_percent"]}
        return out
    for req in ("ground_over_crank", "coupler_over_crank", "window_deg"):
        if req not in kv:
            raise DesignError(f"{k}.{req}", "is required")
    g = positive(f"{k}.ground_over_crank", kv["ground_over_crank"])
    b = positive(f"{k}.coupler_over_crank", kv["coupler_over_crank"])
    w = positive(f"{k}.window_deg", kv["window_deg"])
    if w >= 360:
        raise DesignError(f"{k}.window_deg", f"a crank window must be shorter than one turn, got {w:g}")
    if ("crank" in kv) == ("stroke" in kv):
        raise DesignError(f"{k}.crank", "give exactly one of crank (mm) or stroke (mm)")
    cell = hoeken_cells([g], [b], w, samples=output_samples)[0]
    ratio = cell["straightness_per_stroke_percent"]
    if not math.isfinite(ratio):
        raise DesignError(f"{k}.ground_over_crank", f"ground/crank {g:g} with coupler/crank {b:g} "
                                                    f"does not assemble over the {w:g} deg window "
                                                    "without a toggle (a blank cell of the chart)")
    crank = positive(f"{k}.crank", kv["crank"]) if "crank" in kv else \
        positive(f"{k}.stroke", kv["stroke"]) / cell["stroke_over_crank"]
    name = string(f"{k}.name", kv.get("name", "hoeken_nomogram"))
    spec = spec_from_dict({"schema": 1, "name": name, "synthesis": {
        "method": "optimize", "family": "hoeken", "output_samples": output_samples,
        "line": {"stroke": crank * cell["stroke_over_crank"], "window_deg": w}}})
    data = design_data(spec, ground=g * crank, crank=crank, coupler=b * crank, walker=b * crank,
                       branch=1, tracer=(2 * b * crank, 0.0), start_deg=180.0 - w / 2,
                       end_deg=180.0 + w / 2,
                       description=f"Hoeken four-bar read off the hoeken nomogram: ground/crank "
                                    f"{g:g}, coupler/crank {b:g}, {w:g} deg window")
    fig = verify_design(spec, data, check_line=False)
    fig["method"] = "nomogram"
    fig["nomogram"] = {"chart": "hoeken", "point": {"ground_over_crank": g,
                                                    "coupler_over_crank": b, "window_deg": w},
                       "chart_value_percent": ratio, "mu_min_deg": cell["mu_min_deg"],
                       "mu_max_deg": cell["mu_max_deg"]}
    hdr = header_lines(spec, fig)
    hdr[0] = "Made by `cadgen synth --from-nomogram hoeken` (no search)."
    return Outcome(data=data, figures=fig, header=hdr)
