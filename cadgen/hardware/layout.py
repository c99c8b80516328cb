"""The one bridge from a design + its kinematics to plain part specs (no CAD imports).

Everything a part builder, an exporter or the motion checker needs is here as plain frozen
data: part specs (sizes in mm), z layers, pin lengths, the transform of each part's own frame
at any crank angle, and the list of part pairs with their relation.

Frames: every part is built in its own frame with its material on ``0 <= z <= height``;
``part_transforms`` gives the 4x4 matrix taking that frame to the world at each crank angle.
World: the base plate's top face is z = 0; four-bar pivots A0 = (0, 0), B0 = (ground, 0);
the Cardan ring centre O = (0, 0).

Link frames: crank origin A0, +x towards A; coupler origin A, +x towards B (so the tracer is at
its design (u, v)); walker origin B0, +x towards B; carrier origin O, +x towards the planet
centre; planet and tracer plate: the planet's own frame (a tooth on +x, see
:mod:`cadgen.standards.involute`); pins, spacers: origin on the pin axis.

Stacking (z layers, bottom up; gap ``hardware.layer_gap`` between all stacked parts):
four-bar: base, then crank / walker / coupler in the first order (of all six) in which every
link stays clear of each pin stack that passes through its layer over the whole motion (the
full turn if the crank turns fully, else the design interval); the coupler on top is tried
first so the tracer pin points up into free space. ``hardware.layer_order`` replaces the search
by the designer's order, honoured as given (links may share a layer; what does not clear is a
warning, never a silent fix). Pin stacks of different joints are then kept apart
(:func:`_revolved_clearance`: spacers reduced, facing pin ends refused naming
``hardware.pin_protrusion``). Cardan: base, carrier, gears (the ring
raised on spacers), tracer plate: the tracer pin is on the top layer, pointing up, so it never
passes through the carrier's layer, and the carrier runs below the ring's teeth.
"""
from __future__ import annotations

import itertools
import math
from dataclasses import asdict, dataclass, field

import numpy as np

from ..design.tables import fitted
from ..errors import DesignError
from .specs import (  # noqa: F401  (re-exported: the layout's vocabulary)
    Line,
    Arc,
    Hole,
    PlateSpec,
    PinSpec,
    SpacerSpec,
    GearSpec,
    _hull_edges,
    hull_outline,
    link_outline,
    plate_outline,
    outline_polygon,
    _seg_dist,
    _poly_dist,
)

@dataclass(frozen=True, kw_only=True)
class PartLayout:
    """One part instance: its spec, its z offset, how it moves, how it looks."""

    name: str
    role: str            # crank, coupler, walker, carrier, planet, ring, tracer_plate, base, pin, spacer
    spec: object
    z: float             # world z of the part frame's z = 0
    height: float
    motion: str          # fixed | crank | coupler | walker | carrier | planet | point:<joint>
    colour: tuple[float, float, float, float]
    flat: bool
    description: str = ""

    def to_dict(self) -> dict:
        return {"name": self.name, "role": self.role, "spec": self.spec.to_dict(), "z": self.z,
                "height": self.height, "motion": self.motion, "colour": list(self.colour),
                "flat": self.flat, "description": self.description}


@dataclass(frozen=True)
class PartPair:
    """Two parts and their relation: "joint" (connected: a pin in its bore, a spacer on its pin,
    two links on one pin, parts fixed together), "gear" (meshing teeth) or "free"."""

    a: str
    b: str
    relation: str
    via: str = ""


@dataclass(frozen=True, kw_only=True)
class Layout:
    name: str
    kind: str
    parts: dict            # name -> PartLayout, bottom-up order
    pairs: tuple[PartPair, ...]
    layers: dict           # role -> layer index (links) / z ranges
    start: float           # start crank angle (rad)
    sweep: tuple[float, float]   # crank interval (rad) the layering was checked over
    warnings: tuple[str, ...] = ()
    extra: dict = field(default_factory=dict)

    def to_dict(self) -> dict:
        return {"name": self.name, "kind": self.kind,
                "parts": {k: v.to_dict() for k, v in self.parts.items()},
                "pairs": [asdict(p) for p in self.pairs], "layers": self.layers,
                "start_deg": math.degrees(self.start),
                "sweep_deg": [math.degrees(s) for s in self.sweep],
                "warnings": list(self.warnings), **self.extra}


COLOURS = {
    "base": (0.55, 0.57, 0.60, 1.0), "crank": (0.85, 0.20, 0.18, 1.0),
    "carrier": (0.85, 0.20, 0.18, 1.0), "coupler": (0.15, 0.40, 0.80, 1.0),
    "walker": (0.20, 0.65, 0.30, 1.0), "tracer_plate": (0.55, 0.30, 0.75, 1.0),
    "ring": (0.90, 0.55, 0.10, 1.0), "planet": (0.95, 0.80, 0.15, 1.0),
    "pin": (0.80, 0.80, 0.82, 1.0), "shaft": (0.70, 0.70, 0.72, 1.0),
    "spacer": (0.80, 0.70, 0.35, 1.0),
}


def _mat(x, y, z, ang) -> np.ndarray:
    """(n, 4, 4) matrices: rotation ang (rad) about z, then translation (x, y, z)."""
    x, y, ang = np.broadcast_arrays(np.asarray(x, float), np.asarray(y, float), np.asarray(ang, float))
    n = x.shape[0]
    m = np.zeros((n, 4, 4))
    c, s = np.cos(ang), np.sin(ang)
    m[:, 0, 0], m[:, 0, 1], m[:, 1, 0], m[:, 1, 1] = c, -s, s, c
    m[:, 2, 2] = m[:, 3, 3] = 1.0
    m[:, 0, 3], m[:, 1, 3], m[:, 2, 3] = x, y, z
    return m


def _gear_pair(design):
    from ..standards.involute import GearPairSpec
    g = design.table("gears")
    lk = design.linkage
    return GearPairSpec(module=lk.module, z_ring=lk.ring_teeth,
                        pressure_angle_deg=g["pressure_angle_deg"], backlash=g["backlash"],
                        planet_share=g["planet_share"], profile_shift=g["profile_shift"],
                        addendum_coef=g["addendum_coef"], dedendum_coef=g["dedendum_coef"],
                        planet_root_fillet_coef=g["planet_root_fillet_coef"],
                        allow_undercut=g["allow_undercut"])


def _sweep_interval(design) -> tuple[float, float]:
    if design.kind == "cardan":
        return (0.0, 2 * math.pi)
    fb = design.mechanism()
    th = np.linspace(0, 2 * math.pi, 721)
    if fb.motion(th).ok.all():
        return (0.0, 2 * math.pi)
    return (design.motion.start, design.motion.end)


# ----------------------------------------------------------------------------- layout
_CACHE: dict[str, Layout] = {}


def layout(design) -> Layout:
    """The layout of a design (cached by the design's digest)."""
    key = design.digest
    if key not in _CACHE:
        _CACHE[key] = _fourbar(design) if design.kind == "fourbar" else _cardan(design)
    return _CACHE[key]


class _Builder:
    def __init__(self, design):
        self.design = design
        self.hw = design.table("hardware")
        self.parts: dict[str, PartLayout] = {}
        self.joints: list[tuple[str, str, str]] = []   # (a, b, via)
        self.ends: dict[str, tuple[str, str]] = {}      # pin -> kind of its (bottom, top) end

    def add(self, name, role, spec, z, height, motion, flat, description="", colour=None):
        self.parts[name] = PartLayout(name=name, role=role, spec=spec, z=float(z),
                                      height=float(height), motion=motion,
                                      colour=colour or COLOURS.get(role, (0.7, 0.7, 0.7, 1.0)),
                                      flat=flat, description=description)

    def join(self, a, b, via):
        self.joints.append((a, b, via))

    def pin_stack(self, joint, members, *, diameter, bore_d, bottom, top, role="pin",
                  description="", bare=False, ends=("protrusion", "protrusion")):
        """A pin at ``joint`` through ``members`` [(part name, z0, z1)], spacers in the gaps.

        ``ends``: what the pin's (bottom, top) end is: "protrusion" (``pin_protrusion`` beyond
        the outermost member, for a clip), "extension", "stylus" or "shaft"."""
        hw = self.hw
        name = f"{role}_{joint}"
        self.ends[name] = tuple(ends)
        self.add(name, role, PinSpec(diameter=round(diameter, 6), length=round(top - bottom, 6)),
                 bottom, top - bottom, f"point:{joint}", False, description)
        ms = sorted(members, key=lambda m: m[1])
        for m in ms:
            self.join(name, m[0], f"{role} {joint}")
        for k, (lo, hi) in enumerate(zip(ms, ms[1:])):
            self.join(lo[0], hi[0], f"{role} {joint}")
            gap = hi[1] - lo[2]
            if bare and gap > hw["layer_gap"] + 1e-9:
                # the pin crosses another layer bare: a washer on each joined face
                wt = hw["layer_gap"] / 2
                od = max(hw["spacer_diameter"], bore_d + 2 * hw["min_wall"])
                for tag, z0, other in (("lo", lo[2], lo[0]), ("hi", hi[1] - wt, hi[0])):
                    sname = f"washer_{joint}_{tag}"
                    self.add(sname, "spacer", SpacerSpec(outer_diameter=round(od, 6),
                                                         inner_diameter=round(bore_d, 6),
                                                         length=round(wt, 6)),
                             z0, wt, f"point:{joint}", True, f"washer on {role} {joint}")
                    self.join(sname, name, f"{role} {joint}")
                    self.join(sname, other, f"{role} {joint}")
            elif gap > 1e-9:
                sname = f"spacer_{joint}" + (f"_{k + 1}" if len(ms) > 2 else "")
                od = max(hw["spacer_diameter"], bore_d + 2 * hw["min_wall"])
                spec = SpacerSpec(outer_diameter=round(od, 6), inner_diameter=round(bore_d, 6),
                                  length=round(gap, 6))
                self.add(sname, "spacer", spec, lo[2], gap, f"point:{joint}", True,
                         f"spacer on {role} {joint}")
                for other in (name, lo[0], hi[0]):
                    self.join(sname, other, f"{role} {joint}")
        return name

    def pairs(self, gear_pairs=()):
        names = list(self.parts)
        rel = {}
        for a, b, via in self.joints:
            rel.setdefault(frozenset((a, b)), ("joint", via))
        for a, b, via in gear_pairs:
            rel[frozenset((a, b))] = ("gear", via)
        out = []
        for a, b in itertools.combinations(names, 2):
            r, via = rel.get(frozenset((a, b)), ("free", ""))
            out.append(PartPair(a, b, r, via))
        return tuple(out)


def _base_plate(hw, centres, holes, margin_r):
    """Rounded-rectangle base around points with mounting holes at its corner centres."""
    xs = [c[0] for c in centres]
    ys = [c[1] for c in centres]
    x0, x1 = min(xs) - margin_r, max(xs) + margin_r
    y0, y1 = min(ys) - margin_r, max(ys) + margin_r
    R = hw["base_margin"]
    corners = [(x0, y0), (x1, y0), (x1, y1), (x0, y1)]
    mh = tuple(Hole(x, y, hw["mount_hole_diameter"], "mount") for x, y in corners)
    return PlateSpec(bosses=tuple((x, y, R) for x, y in corners), holes=tuple(holes) + mh,
                     thickness=hw["base_thickness"], shape="hull")


FOURBAR_LINKS = ("crank", "walker", "coupler")


def _order_text(levels: dict) -> str:
    """'crank/walker/coupler' bottom-up; links sharing a layer joined by '+'."""
    by = {}
    for n, k in levels.items():
        by.setdefault(k, []).append(n)
    return "/".join("+".join(sorted(by[k], key=FOURBAR_LINKS.index)) for k in sorted(by))


def _revolved_clearance(B_, pts: dict, design, warnings: list) -> dict:
    """Keep the pin stacks (pins, shafts, spacers, washers) of different joints apart.

    For every two revolved parts on different axes: their least distance over the sweep (the
    xy distance of the axes at ``pts``, poses over the layout sweep, and the axial gap of their
    z ranges) must be at least ``checks.min_clearance`` + 2 ``checks.mesh_linear`` (what
    ``cadgen check`` needs to prove it on the meshes). Where it is not:

    * a spacer or washer is reduced to the largest outer diameter that clears (rounded down to
      0.1 mm; recorded in ``layers.spacer_diameters``); below its bore + 1 mm -> DesignError
      naming ``hardware.spacer_diameter``;
    * two pin ends that protrude (``hardware.pin_protrusion``) into the same layer gap from both
      sides and pass over each other -> DesignError naming ``hardware.pin_protrusion``
      (2 x pin_protrusion + min_clearance + 2 x mesh_linear must be <= layer_gap there);
    * any other two pins (an extension, a stylus: the designer's choice) -> a warning; the
      layout honours it and ``cadgen check`` reports the collision.
    """
    hw = B_.hw
    chk = design.table("checks")
    clear = chk["min_clearance"]
    need = clear + 2 * chk["mesh_linear"]
    n_pose = len(next(iter(pts.values())))
    rev = {}
    for name, p in B_.parts.items():
        if not isinstance(p.spec, (PinSpec, SpacerSpec)):
            continue
        if p.motion.startswith("point:"):
            axis, xy = p.motion[6:], pts[p.motion[6:]]
        elif p.motion.startswith("fixed:"):
            x, y = (float(q) for q in p.motion[6:].split(","))
            axis, xy = name, np.full(n_pose, complex(x, y))
        else:  # pragma: no cover
            continue
        r = (p.spec.diameter if isinstance(p.spec, PinSpec) else p.spec.outer_diameter) / 2
        rev[name] = (axis, xy, r, p.z, p.z + p.height, isinstance(p.spec, SpacerSpec))
    limit: dict[str, tuple[float, str, float]] = {}
    for na, nb in itertools.combinations(rev, 2):
        ax_a, xa, ra, za0, za1, sa = rev[na]
        ax_b, xb, rb, zb0, zb1, sb = rev[nb]
        if ax_a == ax_b or (ax_a == na and ax_b == nb):   # one axis, or two fixed parts
            continue
        dz = max(zb0 - za1, za0 - zb1)
        if dz >= need:
            continue
        dxy = float(np.nanmin(np.abs(xa - xb)))
        w = dxy - ra - rb
        dist = math.hypot(max(dz, 0.0), max(w, 0.0)) if (dz >= 0 or w >= 0) else min(dz, w)
        if dist >= need:
            continue
        if sa or sb:
            # the radius this spacer may have (w: shared by two spacers)
            w_req = need if dz < 0 else math.sqrt(need * need - dz * dz)
            room = dxy - w_req                   # for the two radii together
            for nm, s_, r_other, other in ((na, sa, rb, nb), (nb, sb, ra, na)):
                if not s_:
                    continue
                rmax = (room / 2) if (sa and sb) else room - r_other
                if nm not in limit or rmax < limit[nm][0]:
                    limit[nm] = (rmax, other, dxy)
            continue
        if dz >= 0:
            below, above = (na, nb) if za1 <= zb0 else (nb, na)
            kinds = (B_.ends.get(below, ("", ""))[1], B_.ends.get(above, ("", ""))[0])
            if kinds == ("protrusion", "protrusion"):
                pp, g = hw["pin_protrusion"], hw["layer_gap"]
                pp_max = math.floor((g - need) / 2 * 1000) / 1000
                g_min = math.ceil((2 * pp + need) * 1000) / 1000
                raise DesignError(
                    "hardware.pin_protrusion",
                    f"{_f3(pp)} mm: the ends of {below} and {above} protrude into the same "
                    f"{_f3(g)} mm layer gap from both sides ({_f3(dz)} mm apart) and pass over "
                    f"each other (axes {_f3(dxy)} mm apart); where pin stacks on adjacent layers "
                    f"pass over each other, 2 x hardware.pin_protrusion + checks.min_clearance + "
                    f"2 x checks.mesh_linear must be <= hardware.layer_gap: set "
                    + (f"hardware.pin_protrusion <= {pp_max:g} or " if pp_max >= 0 else "")
                    + f"hardware.layer_gap >= {g_min:g}")
        warnings.append(f"{na} and {nb} come within {dist:.3f} mm of each other "
                        f"(< checks.min_clearance {clear:g} mm)")
    reduced = {}
    for nm, (rmax, other, dxy) in limit.items():
        p = B_.parts[nm]
        sp = p.spec
        od = math.floor(2 * rmax * 10 + 1e-9) / 10
        least = sp.inner_diameter + 1.0
        if od < least:
            raise DesignError(
                "hardware.spacer_diameter",
                f"{nm} passes {dxy:.3f} mm (axis to axis) from {other}: no spacer of at least "
                f"{least:.3g} mm (its bore + 1 mm) keeps checks.min_clearance {clear:g} mm; "
                f"set hardware.layer_order so that these pin stacks do not share a layer gap, "
                f"or lower checks.min_clearance or hardware.pin_diameter")
        if od < sp.outer_diameter:
            from dataclasses import replace
            B_.parts[nm] = replace(p, spec=replace(sp, outer_diameter=round(od, 6)))
            reduced[nm] = od
    return {"spacer_diameters": reduced}


def _f3(x: float) -> str:
    return f"{x:.3g}"


def _fourbar(design) -> Layout:
    hw = design.table("hardware")
    lk = design.linkage
    a, b, c, d = lk.crank, lk.coupler, lk.walker, lk.ground
    u, v = lk.tracer
    bore_d, pin_d = fitted(hw, hw["pin_diameter"])
    sbore_d, shaft_d = fitted(hw, hw["shaft_diameter"])
    t, g = hw["link_thickness"], hw["layer_gap"]
    Rb, Rh = hw["boss_diameter"] / 2, hw["hub_diameter"] / 2
    r_stack = max(hw["spacer_diameter"], pin_d) / 2
    clear = design.table("checks")["min_clearance"]

    # ---- choose the stacking order
    sweep = _sweep_interval(design)
    th = np.linspace(sweep[0], sweep[1], 721)
    fb = design.mechanism()
    m = fb.motion(th)
    ok = m.ok
    A, B = m.A[ok], m.B[ok]
    T = m.tracer.position[ok]
    A0, B0 = np.zeros_like(A), np.full_like(A, complex(d, 0))
    w2 = hw["link_width"] / 2
    fil = hw["fillet_radius"]

    def dogbone(J1, J2, R1, R2, L):
        """Distance function of a two-boss link (conservative over its fillets)."""
        if w2 >= min(R1, R2) - 1e-9:
            return lambda p: _seg_dist(p, J1, J2) - max(R1, R2)
        s1 = math.sqrt((R1 + fil) ** 2 - (w2 + fil) ** 2)
        s2 = math.sqrt((R2 + fil) ** 2 - (w2 + fil) ** 2)
        if s1 + s2 > L:
            return lambda p: _seg_dist(p, J1, J2) - max(R1, R2)
        u_ = (J2 - J1) / L
        return lambda p: np.minimum.reduce([_seg_dist(p, J1, J1 + s1 * u_) - R1,
                                            _seg_dist(p, J2 - s2 * u_, J2) - R2,
                                            _seg_dist(p, J1, J2) - w2])

    shapes = {  # link -> distance function of a point array to the link's outline
        "crank": dogbone(A0, A, Rh, Rb, a),
        "walker": dogbone(B0, B, Rb, Rb, c),
        "coupler": (lambda p, V=([A, B, T] if (u, v) != (0.0, 0.0) else [A, B]): _poly_dist(p, V) - Rb),
    }
    pts = {"A0": A0, "B0": B0, "A": A, "B": B, "T": T}
    has_T = (u, v) != (0.0, 0.0) and (u, v) != (b, 0.0)
    # joint -> the layers it joins ("base" is the base plate)
    joins = {"A0": ("base", "crank"), "B0": ("base", "walker"), "A": ("crank", "coupler"),
             "B": ("walker", "coupler")}
    if has_T:
        joins["T"] = ("coupler",)
    r_pin = {j: (shaft_d if j == "A0" else pin_d) / 2 for j in joins}
    pp, ext = hw["pin_protrusion"], hw["pin_extension"]
    tb = hw["base_thickness"]
    down = hw["tracer_pin"] == "down"
    L_T = hw["tracer_pin_length"]

    def z_range(n, z_of):
        return (-tb, 0.0) if n == "base" else (z_of[n], z_of[n] + t)

    def pin_span(j, z_of):
        """(bottom, top, spacer zone lo, spacer zone hi) of the pin stack at joint j (mm)."""
        ms = sorted((z_range(n, z_of) for n in joins[j]), key=lambda r: r[0])
        lo, hi = ms[0], ms[-1]
        if j == "T":
            zc0, zc1 = lo
            return ((zc0 - L_T, zc1 + pp, 0.0, 0.0) if down else (zc0 - pp, zc1 + L_T, 0.0, 0.0))
        bottom = -tb - hw["shaft_extension"] if j == "A0" else lo[0] - pp
        return (bottom, hi[1] + pp + ext.get(j, 0.0), lo[1], hi[0])

    def evaluate(levels):
        """(levels, worst clearance of a link to a pin stack crossing its layer, what, bare)."""
        z_of = {n: g + levels[n] * (t + g) for n in levels}
        worst, worst_what, bare, crossing = math.inf, "", set(), set()
        for j in joins:
            bottom, top, s0, s1 = pin_span(j, z_of)
            spacer, naked = [], []
            for link in levels:
                if link in joins[j]:
                    continue
                zl0, zl1 = z_of[link], z_of[link] + t
                if min(top, zl1) - max(bottom, zl0) <= 1e-9:
                    continue
                dl = float(np.min(shapes[link](pts[j])))
                (spacer if zl0 >= s0 - 1e-9 and zl1 <= s1 + 1e-9 else naked).append((dl, link))
            # a pin stack crossing a link's layer between its members wears a spacer; if that
            # does not clear, the bare pin crosses it (the joined parts located by washers);
            # beyond its members (the stylus, an extension) the pin is bare
            if spacer and min(spacer)[0] - r_stack < clear:
                bare.add(j)
            if naked:
                crossing.add(j)
            for dl, link in spacer + naked:
                dist = dl - (r_stack if (dl, link) in spacer and j not in bare else r_pin[j])
                if dist < worst:
                    worst, worst_what = dist, f"{link} vs pin stack {j}"
        return (levels, worst, worst_what, bare, crossing)

    if hw["layer_order"] == "auto":
        orders = [("crank", "walker", "coupler"), ("walker", "crank", "coupler"),
                  ("crank", "coupler", "walker"), ("walker", "coupler", "crank"),
                  ("coupler", "crank", "walker"), ("coupler", "walker", "crank")]
        evals = [evaluate({n: i for i, n in enumerate(o)}) for o in orders]
        feasible = [e for e in evals if e[1] >= clear]
    else:   # the designer's order, honoured as given (two links may share a layer)
        evals = [evaluate({n: k for k, layer in enumerate(hw["layer_order"]) for n in layer})]
        feasible = [e for e in evals if e[1] >= clear]
    warnings = []
    if feasible:
        levels, worst, _, bare, crossing = feasible[0]
    else:
        levels, worst, what, bare, crossing = max(evals, key=lambda e: e[1])
        warnings.append(f"no stacking order keeps every link clear of the pin stacks crossing its "
                        f"layer; {'best' if len(evals) > 1 else 'hardware.layer_order'} "
                        f"{_order_text(levels)} with {worst:.3f} mm ({what})")
    order = tuple(sorted(levels, key=lambda n: (levels[n], FOURBAR_LINKS.index(n))))
    lev = levels
    z_of = {n: g + lev[n] * (t + g) for n in order}
    # links sharing a layer must not meet: a conservative gap from sampled skeletons
    skel = {"crank": ([(A0, A)], max(Rh, Rb)), "walker": ([(B0, B)], Rb),
            "coupler": ([(A, B), (B, T), (T, A)] if has_T else [(A, B)], Rb)}
    shared = {}
    for la, lb in itertools.combinations(order, 2):
        if lev[la] != lev[lb]:
            continue
        segs, r_a = skel[la]
        s_ = np.linspace(0.0, 1.0, 41)[:, None]
        gap_ab = min(float(np.nanmin(shapes[lb](p0[None, :] + s_ * (p1 - p0)[None, :]))) for p0, p1 in segs) - r_a
        shared[f"{la}|{lb}"] = gap_ab
        if gap_ab < clear:
            warnings.append(f"hardware.layer_order puts {la} and {lb} on one layer, and they come "
                            f"within {gap_ab:.3f} mm of each other (< 0: they collide)")

    B_ = _Builder(design)
    margin = max(Rh, Rb, hw["spacer_diameter"] / 2) + hw["base_margin"]
    base = _base_plate(hw, [(0.0, 0.0), (d, 0.0)],
                       [Hole(0.0, 0.0, round(sbore_d, 6), "shaft A0"),
                        Hole(d, 0.0, round(bore_d, 6), "pin B0")], margin)
    B_.add("base", "base", base, -tb, tb, "fixed", True, "base plate with both fixed pivots")
    fil = hw["fillet_radius"]
    crank = PlateSpec(bosses=((0.0, 0.0, Rh), (a, 0.0, Rb)),
                      holes=(Hole(0.0, 0.0, round(sbore_d, 6), "shaft A0"), Hole(a, 0.0, round(bore_d, 6), "pin A")),
                      thickness=t, shape="link", web_width=hw["link_width"], fillet=fil)
    walker = PlateSpec(bosses=((0.0, 0.0, Rb), (c, 0.0, Rb)),
                       holes=(Hole(0.0, 0.0, round(bore_d, 6), "pin B0"), Hole(c, 0.0, round(bore_d, 6), "pin B")),
                       thickness=t, shape="link", web_width=hw["link_width"], fillet=fil)
    cb = [(0.0, 0.0, Rb), (b, 0.0, Rb)]
    ch = [Hole(0.0, 0.0, round(bore_d, 6), "pin A"), Hole(b, 0.0, round(bore_d, 6), "pin B")]
    if (u, v) != (0.0, 0.0) and (u, v) != (b, 0.0):
        cb.append((u, v, Rb))
        ch.append(Hole(u, v, round(bore_d, 6), "tracer"))
    coupler = PlateSpec(bosses=tuple(cb), holes=tuple(ch), thickness=t, shape="hull")
    for n, spec, desc in (("crank", crank, "input crank A0-A"),
                          ("walker", walker, "walker (rocker) B0-B"),
                          ("coupler", coupler, "coupler A-B with the tracer")):
        B_.add(n, n, spec, z_of[n], t, n, True, desc)
    members = {j: [(n, *z_range(n, z_of)) for n in ms] for j, ms in joins.items()}
    for j in ("A0", "B0", "A", "B"):
        bottom, top, _, _ = pin_span(j, z_of)
        shaft = j == "A0"
        B_.pin_stack(j, members[j], diameter=shaft_d if shaft else pin_d,
                     bore_d=sbore_d if shaft else bore_d, bottom=bottom, top=top,
                     role="shaft" if shaft else "pin",
                     description=("input shaft at A0" if shaft else
                                  "fixed pivot pin B0" if j == "B0" else f"joint pin {j}"),
                     bare=j in bare, ends=("shaft" if shaft else "protrusion",
                                           "extension" if ext.get(j) else "protrusion"))
    if has_T:
        bottom, top, _, _ = pin_span("T", z_of)
        B_.pin_stack("T", members["T"], diameter=pin_d, bore_d=bore_d, bottom=bottom, top=top,
                     role="tracer_pin", description=f"tracer pin (stylus, pointing {hw['tracer_pin']})",
                     ends=("stylus", "protrusion") if down else ("protrusion", "stylus"))
    post = _revolved_clearance(B_, pts, design, warnings)
    return Layout(name=design.name, kind="fourbar", parts=B_.parts, pairs=B_.pairs(),
                  layers={"order": list(order), "z": z_of, "min_stack_clearance": worst,
                          "bare_pins": sorted(bare | crossing),
                          "levels": dict(lev), "shared_layers": shared,
                          "evaluated": [{"order": _order_text(o), "clearance": w, "worst": s_}
                                        for o, w, s_, _, _ in evals], **post},
                  start=design.motion.start, sweep=sweep, warnings=tuple(warnings),
                  extra={"fits": _fit_info(hw)})


def _fit_info(hw) -> dict:
    bore_d, pin_d = fitted(hw, hw["pin_diameter"])
    sbore_d, shaft_d = fitted(hw, hw["shaft_diameter"])
    return {"fit": hw["fit"], "pin": {"nominal": hw["pin_diameter"], "bore": bore_d, "pin": pin_d},
            "shaft": {"nominal": hw["shaft_diameter"], "bore": sbore_d, "shaft": shaft_d}}


def planet_phase(design) -> float:
    """Rotation (rad) of the planet's frame at carrier angle 0: the phase that meshes with the
    ring (:func:`cadgen.standards.involute.planet_phase_for_mesh`) plus ``gears.planet_phase_teeth``
    planet tooth pitches (0 for a sound design; 0.5 puts the planet's teeth on the ring's)."""
    from ..standards.involute import planet_phase_for_mesh
    z = design.linkage.ring_teeth
    extra = design.table("gears").get("planet_phase_teeth", 0.0)
    return planet_phase_for_mesh(z, z // 2, 0.0) + extra * 2 * math.pi / (z // 2)


def _cardan(design) -> Layout:
    hw = design.table("hardware")
    gt = design.table("gears")
    lk = design.linkage
    pair = _gear_pair(design)
    from ..standards.involute import split_backlash
    th_p, wi_r = split_backlash(pair.backlash, pair.planet_share)
    r = lk.ring_radius / 2
    bore_d, pin_d = fitted(hw, hw["pin_diameter"])
    sbore_d, shaft_d = fitted(hw, hw["shaft_diameter"])
    t, g, fw = hw["link_thickness"], hw["layer_gap"], gt["face_width"]
    Rb, Rh = hw["boss_diameter"] / 2, hw["hub_diameter"] / 2
    tb, pp = hw["base_thickness"], hw["pin_protrusion"]
    wall = hw["min_wall"]
    warnings = []

    z_car = g
    z_gear = z_car + t + g
    z_plate = z_gear + fw + g
    # ---- ring gear with its flange on spacers
    r_rim = pair.ring.root_radius + gt["rim_thickness"]
    fwid = gt["flange_width"]
    nb = gt["bolt_count"]
    bolt_phase = 180.0 / max(nb, 1)
    ring_params = dict(module=lk.module, teeth=lk.ring_teeth, face_width=fw,
                       rim_thickness=gt["rim_thickness"], flange_thickness=gt["flange_thickness"],
                       flange_outer_diameter=round(2 * (r_rim + fwid), 6),
                       bolt_circle_diameter=round(2 * (r_rim + fwid / 2), 6),
                       bolt_hole_diameter=gt["bolt_hole_diameter"], bolt_count=nb,
                       bolt_phase_deg=bolt_phase, pressure_angle_deg=gt["pressure_angle_deg"],
                       backlash=wi_r, profile_shift=gt["profile_shift"],
                       addendum_coef=gt["addendum_coef"], dedendum_coef=gt["dedendum_coef"])
    ring = GearSpec(kind="ring", params=tuple(sorted(ring_params.items())))
    # ---- planet with the screws that fix the tracer plate
    e_vec = complex(*lk.tracer) * complex(math.cos(-planet_phase(design)), math.sin(-planet_phase(design)))
    e = abs(e_vec)
    screw = hw["plate_screw_diameter"]
    rs = bore_d / 2 + wall + screw / 2
    arm = math.atan2(e_vec.imag, e_vec.real) if e > 0 else 0.0
    screws = tuple(Hole(round(rs * math.cos(arm + s), 9), round(rs * math.sin(arm + s), 9), screw, "plate screw")
                   for s in (math.pi / 2, -math.pi / 2))
    planet_params = dict(module=lk.module, teeth=lk.ring_teeth // 2, face_width=fw,
                         bore_diameter=round(bore_d, 6), pressure_angle_deg=gt["pressure_angle_deg"],
                         backlash=th_p, profile_shift=gt["profile_shift"],
                         addendum_coef=gt["addendum_coef"], dedendum_coef=gt["dedendum_coef"],
                         root_fillet_coef=gt["planet_root_fillet_coef"])
    planet = GearSpec(kind="planet", params=tuple(sorted(planet_params.items())), holes=screws)
    # ---- carrier: hub at O, arm to the planet pin
    carrier = PlateSpec(bosses=((0.0, 0.0, Rh), (r, 0.0, Rb)),
                        holes=(Hole(0.0, 0.0, round(sbore_d, 6), "shaft O"), Hole(r, 0.0, round(bore_d, 6), "planet pin")),
                        thickness=t, shape="link", web_width=hw["link_width"], fillet=hw["fillet_radius"])
    # ---- tracer plate in the planet frame
    R_hub_p = rs + screw / 2 + wall
    R_hub_p = max(R_hub_p, Rb)
    plate_holes = [Hole(0.0, 0.0, round(bore_d, 6), "planet pin"), *screws]
    bosses = [(0.0, 0.0, R_hub_p)]
    if e > 0:
        tx, ty = round(e_vec.real, 9), round(e_vec.imag, 9)
        bosses.append((tx, ty, Rb))
        plate_holes.append(Hole(tx, ty, round(bore_d, 6), "tracer"))
    plate = PlateSpec(bosses=tuple(bosses), holes=tuple(plate_holes), thickness=t, shape="link",
                      web_width=hw["link_width"], fillet=hw["fillet_radius"])
    # ---- base
    reach = r + max(Rb, hw["spacer_diameter"] / 2)
    r_bc = r_rim + fwid / 2
    sp_od = gt["bolt_hole_diameter"] + 2 * wall
    if reach + design.table("checks")["min_clearance"] > r_bc - sp_od / 2:
        warnings.append("the carrier arm reaches the ring's spacers")
    bolts = [(r_bc * math.cos(math.radians(bolt_phase) + 2 * math.pi * i / nb),
              r_bc * math.sin(math.radians(bolt_phase) + 2 * math.pi * i / nb)) for i in range(nb)]
    R_fl = r_rim + fwid
    base = _base_plate(hw, [(-R_fl, -R_fl), (R_fl, R_fl)],
                       [Hole(0.0, 0.0, round(sbore_d, 6), "shaft O")]
                       + [Hole(round(x, 9), round(y, 9), gt["bolt_hole_diameter"], "ring bolt") for x, y in bolts],
                       0.0)

    B_ = _Builder(design)
    B_.add("base", "base", base, -tb, tb, "fixed", True, "base plate: shaft bearing and ring mount")
    B_.add("carrier", "carrier", carrier, z_car, t, "carrier", True, "crank (carrier): hub at O, arm to the planet pin")
    for i, (x, y) in enumerate(bolts):
        sp = SpacerSpec(outer_diameter=round(sp_od, 6), inner_diameter=gt["bolt_hole_diameter"], length=z_gear)
        nm = f"ring_spacer_{i + 1}"
        B_.add(nm, "spacer", sp, 0.0, z_gear, f"fixed:{x:.9f},{y:.9f}", True, "ring standoff")
        B_.join(nm, "base", "ring bolt")
    B_.add("ring", "ring", GearSpec(kind="ring", params=ring.params), z_gear, fw, "fixed", False,
           "internal ring gear with mounting flange")
    for i in range(nb):
        B_.join(f"ring_spacer_{i + 1}", "ring", "ring bolt")
    B_.add("planet", "planet", planet, z_gear, fw, "planet", True, "planet gear")
    B_.add("tracer_plate", "tracer_plate", plate, z_plate, t, "planet", True,
           "tracer plate fixed to the planet")
    B_.join("planet", "tracer_plate", "plate screws")
    ext = hw["pin_extension"]
    B_.pin_stack("O", [("base", -tb, 0.0), ("carrier", z_car, z_car + t)], diameter=shaft_d,
                 bore_d=sbore_d, bottom=-tb - hw["shaft_extension"],
                 top=z_car + t + pp + ext.get("O", 0.0), role="shaft",
                 description="input shaft at the ring centre",
                 ends=("shaft", "extension" if ext.get("O") else "protrusion"))
    B_.pin_stack("A", [("carrier", z_car, z_car + t), ("planet", z_gear, z_gear + fw),
                       ("tracer_plate", z_plate, z_plate + t)], diameter=pin_d, bore_d=bore_d,
                 bottom=z_car - pp, top=z_plate + t + pp + ext.get("A", 0.0),
                 description="planet pin",
                 ends=("protrusion", "extension" if ext.get("A") else "protrusion"))
    if e > 0:
        B_.pin_stack("T", [("tracer_plate", z_plate, z_plate + t)], diameter=pin_d, bore_d=bore_d,
                     bottom=z_plate - pp, top=z_plate + t + hw["tracer_pin_length"],
                     role="tracer_pin", description="tracer pin (stylus)",
                     ends=("protrusion", "stylus"))
    mo = design.mechanism().motion(np.linspace(0.0, 2 * math.pi, 721))
    post = _revolved_clearance(B_, {"O": np.zeros(721, complex), "A": mo.A,
                                    "T": mo.tracer.position}, design, warnings)
    res = pair.result()
    return Layout(name=design.name, kind="cardan", parts=B_.parts,
                  pairs=B_.pairs(gear_pairs=[("ring", "planet", "involute mesh")]),
                  layers={"order": ["carrier", "gears", "tracer_plate"],
                          "z": {"carrier": z_car, "gears": z_gear, "tracer_plate": z_plate}, **post},
                  start=design.motion.start, sweep=(0.0, 2 * math.pi), warnings=tuple(warnings),
                  extra={"fits": _fit_info(hw), "planet_phase": planet_phase(design),
                         "tracer_local": [e_vec.real, e_vec.imag],
                         "gear_pair": {"centre_distance": res.centre_distance, "backlash": res.backlash,
                                       "contact_ratio": res.contact_ratio,
                                       "interference_ok": res.interference.ok}})


# ----------------------------------------------------------------------------- transforms
def part_transforms(design, theta) -> dict[str, np.ndarray]:
    """World transform (n, 4, 4) of every part's own frame at crank angles ``theta`` (rad, (n,)).

    nan where the linkage does not assemble at that angle.
    """
    lay = layout(design)
    th = np.atleast_1d(np.asarray(theta, dtype=float))
    n = th.shape[0]
    zero = np.zeros(n)
    out = {}
    if lay.kind == "fourbar":
        m = design.mechanism().motion(th)
        d = design.linkage.ground
        pts = {"A0": zero + 0j, "B0": zero + complex(d, 0), "A": m.A, "B": m.B,
               "T": m.tracer.position}
        ang = {"crank": th, "coupler": m.theta3, "walker": m.theta4}
        ref = {"crank": pts["A0"], "coupler": m.A, "walker": pts["B0"]}
        bad = ~m.ok
    else:
        mo = design.mechanism().motion(th)
        ph = planet_phase(design)
        pts = {"O": zero + 0j, "A": mo.A, "T": mo.tracer.position}
        ang = {"carrier": th, "planet": mo.planet_angle + ph}
        ref = {"carrier": pts["O"], "planet": mo.A}
        bad = np.zeros(n, bool)
    for name, p in lay.parts.items():
        mot = p.motion
        if mot == "fixed":
            M = _mat(zero, zero, p.z, zero)
        elif mot.startswith("fixed:"):
            x, y = (float(s) for s in mot[6:].split(","))
            M = _mat(zero + x, zero + y, p.z, zero)
        elif mot.startswith("point:"):
            q = pts[mot[6:]]
            M = _mat(q.real, q.imag, p.z, zero)
        else:
            q = ref[mot]
            M = _mat(q.real, q.imag, p.z, ang[mot])
        if bad.any():
            M[bad] = np.nan
        out[name] = M
    return out


def start_transforms(design) -> dict[str, np.ndarray]:
    """(4, 4) transforms at the design's start pose."""
    return {k: v[0] for k, v in part_transforms(design, [design.motion.start]).items()}


def part_pairs(design) -> tuple[PartPair, ...]:
    return layout(design).pairs


def spec_of(design, name: str):
    return layout(design).parts[name].spec
