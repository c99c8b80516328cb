"""The materials table: strength, stiffness, fatigue and bearing limits, each with its source.

Knows: the materials a cadgen part may be made of (the names ``hardware.material`` and
``hardware.pin_material`` take, with aliases), the worst-case (least) value of every property,
and where each value comes from. Density, yield and tensile strength, modulus and Poisson's
ratio come from bd_materials (the catalogue build123d and bd_warehouse bring: typical-value ranges; we take
the least value of each range, the worst case for strength) where it has the alloy; what it
lacks (aluminium 6082-T6 entirely, fatigue strengths, allowable bearing pressure and p*v
limits) is written here with its source (docs/loads.md lists them). Imports bd_materials
(pure Python, no CAD) lazily, the errors and the standard library.
"""
from __future__ import annotations

from dataclasses import dataclass, field

from ..errors import DesignError

#: share of the yield strength allowed as bearing pressure on a pin subject to rotation
#: (AASHTO LRFD bridge design: pins subject to rotation Fp = 0.40 Fy; not subject 0.80 Fy)
P_ALLOW_ROTATING = 0.40


@dataclass(frozen=True, kw_only=True)
class Material:
    """One material; strengths in MPa (least values), E in MPa, density in g/cm^3.

    fatigue_MPa: fully reversed fatigue strength of a plain specimen at ``fatigue_cycles``
    (for steels the endurance limit Se' = 0.5 Rm, modified by Marin factors where used);
    p_allow_MPa: allowable bearing pressure of a rotating pin joint in this material;
    pv_MPa_m_s: the p*v limit of a dry sliding pair against steel (None: no limit tabulated,
    a lubricated metal pair, not checked)."""

    name: str
    kind: str                 # "steel", "aluminium", "polymer"
    density: float
    E_MPa: float
    poisson: float
    yield_MPa: float
    tensile_MPa: float
    fatigue_MPa: float
    fatigue_cycles: float
    p_allow_MPa: float
    pv_MPa_m_s: float | None
    sources: dict = field(default_factory=dict)

    @property
    def shear_yield_MPa(self) -> float:
        """Yield in shear by von Mises: Re / sqrt(3)."""
        return self.yield_MPa / 3 ** 0.5

    def to_dict(self) -> dict:
        return {k: getattr(self, k) for k in ("name", "kind", "density", "E_MPa", "poisson",
                                              "yield_MPa", "tensile_MPa", "fatigue_MPa",
                                              "fatigue_cycles", "p_allow_MPa", "pv_MPa_m_s")} | {
            "sources": dict(self.sources)}


def _bd(grade: str) -> dict:
    """Least values of a bd_materials grade (MPa, g/cm^3)."""
    import bd_materials
    m = bd_materials.resolve(grade).material
    return {"density": m.density / 1000.0, "E_MPa": m.modulus_of_elasticity.min * 1000.0,
            "poisson": m.poisson_ratio.min, "yield_MPa": float(m.yield_strength.min),
            "tensile_MPa": float(m.tensile_strength.min)}


BD = "bd_materials 0.2.5 grade {g} (least value of its typical range)"
SHIGLEY = ("steel endurance limit Se' = 0.5 Rm for Rm <= 1400 MPa (Budynas & Nisbett, Shigley's "
           "Mechanical Engineering Design, 10th ed., eq. 6-8)")
AASHTO = "0.40 Re: allowable bearing on pins subject to rotation (AASHTO LRFD, as in Civil Engineering Formulas table 10.4)"


def _steel(name, grade):
    v = _bd(grade)
    return Material(name=name, kind="steel", **v, fatigue_MPa=0.5 * v["tensile_MPa"],
                    fatigue_cycles=1e6, p_allow_MPa=P_ALLOW_ROTATING * v["yield_MPa"],
                    pv_MPa_m_s=None,
                    sources={"density, E, poisson, yield, tensile": BD.format(g=grade),
                             "fatigue": SHIGLEY, "p_allow": AASHTO,
                             "pv": "none tabulated: a greased steel joint, not checked"})


def _al6082():
    return Material(
        name="aluminium 6082-T6", kind="aluminium", density=2.70, E_MPa=70000.0, poisson=0.3,
        yield_MPa=250.0, tensile_MPa=290.0, fatigue_MPa=90.0, fatigue_cycles=1e7,
        p_allow_MPa=P_ALLOW_ROTATING * 250.0, pv_MPa_m_s=None,
        sources={"density, E, poisson": "EN 1999-1-1, 3.2.5 (E = 70 000 MPa, nu = 0.3)",
                 "yield, tensile": "EN 1999-1-1 table 3.2: EN AW-6082 T6, the least f_o / f_u over "
                                   "the listed product forms up to 20 mm (250 / 290 MPa)",
                 "fatigue": "indicative: 90 MPa at 1e7 cycles, R = -1, the lower end of published "
                            "S-N data for plain 6082-T6 (no endurance limit; no standard value)",
                 "p_allow": AASHTO, "pv": "none tabulated: a greased steel pin in aluminium, not checked"})


def _polymer(name, grade, fatigue, pv, src_fatigue, src_pv):
    v = _bd(grade)
    return Material(name=name, kind="polymer", **v, fatigue_MPa=fatigue, fatigue_cycles=1e7,
                    p_allow_MPa=P_ALLOW_ROTATING * v["yield_MPa"], pv_MPa_m_s=pv,
                    sources={"density, E, poisson, yield, tensile": BD.format(g=grade),
                             "fatigue": src_fatigue, "p_allow": AASHTO + " (applied to polymers too)",
                             "pv": src_pv})


def _table() -> dict[str, Material]:
    mats = [
        _al6082(),
        _steel("steel C45", "mildsteel_g1045_cold_drawn"),
        _steel("steel 42CrMo4", "alloysteel_g4140_quenched_tempered"),
        _steel("steel S235", "mildsteel_ga36_hot_rolled"),
        _polymer("POM", "pom_generic", 30.0, 0.10,
                 "indicative: about 30 MPa at 1e7 cycles, R = -1 (acetal homopolymer makers' "
                 "design guides give 30-35 MPa at 23 C)",
                 "indicative: 0.10 MPa m/s, dry against steel, continuous (makers' range "
                 "0.05-0.15)"),
        _polymer("PA12 printed", "nylon_pa12_sintered", 15.0, 0.05,
                 "indicative: 15 MPa at 1e7 cycles for laser-sintered PA12 (no standard value; "
                 "printed parts scatter widely: test your own)",
                 "indicative: 0.05 MPa m/s, half of POM's, for a printed bore (no standard value)"),
    ]
    return {m.name: m for m in mats}


#: accepted names -> table name
ALIASES = {"aluminium 6082": "aluminium 6082-T6", "aluminum 6082": "aluminium 6082-T6",
           "6082": "aluminium 6082-T6", "6082-t6": "aluminium 6082-T6",
           "aluminium 6082-t6": "aluminium 6082-T6", "steel": "steel C45", "c45": "steel C45",
           "42crmo4": "steel 42CrMo4", "s235": "steel S235", "pom": "POM", "acetal": "POM",
           "pa12": "PA12 printed", "pa12 printed": "PA12 printed", "steel c45": "steel C45",
           "steel 42crmo4": "steel 42CrMo4", "steel s235": "steel S235"}

_MATERIALS: dict[str, Material] | None = None


def materials() -> dict[str, Material]:
    """The table, name -> :class:`Material` (built once)."""
    global _MATERIALS
    if _MATERIALS is None:
        _MATERIALS = _table()
    return _MATERIALS


def material(name: str, key: str) -> Material:
    """The material called ``name`` (a table name or an alias, case-insensitive); a
    DesignError naming ``key`` lists the known names otherwise."""
    table = materials()
    if name in table:
        return table[name]
    low = name.strip().lower()
    for n in table:
        if n.lower() == low:
            return table[n]
    if low in ALIASES:
        return table[ALIASES[low]]
    raise DesignError(key, f"unknown material {name!r} (known: {', '.join(table)}; aliases "
                           f"{', '.join(sorted(ALIASES))})")
