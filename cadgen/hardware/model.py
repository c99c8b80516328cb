"""The layout's data: part placements, part instances, part pairs, the layout, colours.

Knows: what a laid-out part is (:class:`PartLayout`: its spec, z offset, placement, colour) and
how it moves (:class:`Placement`: the body it rides on, or the joint / fixed point it sits at).
Plain frozen data; imports the standard library only.
"""
from __future__ import annotations

import enum
import math
from dataclasses import asdict, dataclass, field


class Body(enum.Enum):
    """What a part rides on: the ground, a moving link, or a joint (a point of the linkage)."""

    FIXED = "fixed"
    CRANK = "crank"
    COUPLER = "coupler"
    WALKER = "walker"
    CARRIER = "carrier"
    PLANET = "planet"
    POINT = "point"


@dataclass(frozen=True)
class Placement:
    """How a part's frame moves: fixed at the origin or at ``at`` (x, y), turning with a link, or
    translating with a joint (``POINT`` + ``joint``). ``str()`` is the layout.json text:
    ``fixed``, ``fixed:<x>,<y>`` (9 decimals), ``crank`` ... ``planet``, ``point:<joint>``."""

    body: Body
    joint: str | None = None
    at: tuple[float, float] | None = None

    def __post_init__(self):
        if (self.body is Body.POINT) != (self.joint is not None):
            raise ValueError(f"a {self.body.value} placement {'needs' if self.joint is None else 'takes no'} joint")
        if self.at is not None and self.body is not Body.FIXED:
            raise ValueError("only a fixed placement has a point")

    @classmethod
    def fixed(cls, x: float | None = None, y: float | None = None) -> Placement:
        """Fixed at the origin, or at (x, y) kept to the 9 decimals its text carries."""
        return cls(Body.FIXED, at=None if x is None else (float(f"{x:.9f}"), float(f"{y:.9f}")))

    @classmethod
    def point(cls, joint: str) -> Placement:
        return cls(Body.POINT, joint=joint)

    @classmethod
    def on(cls, body: str) -> Placement:
        """The placement of a part turning with the link ``body`` ("crank", ..., "planet")."""
        return cls(Body(body))

    @property
    def rides_link(self) -> bool:
        """True when the part turns with a link (crank, coupler, walker, carrier, planet)."""
        return self.body not in (Body.FIXED, Body.POINT)

    def __str__(self) -> str:
        if self.body is Body.POINT:
            return f"point:{self.joint}"
        if self.at is not None:
            return f"fixed:{self.at[0]:.9f},{self.at[1]:.9f}"
        return self.body.value


@dataclass(frozen=True, kw_only=True)
class PartLayout:
    """One part instance: its spec, its z offset, how it moves, how it looks."""

    name: str
    role: str            # crank, coupler, walker, carrier, planet, ring, tracer_plate, base, pin, spacer
    spec: object
    z: float             # world z of the part frame's z = 0
    height: float
    motion: Placement
    colour: tuple[float, float, float, float]
    flat: bool
    description: str = ""

    def to_dict(self) -> dict:
        return {"name": self.name, "role": self.role, "spec": self.spec.to_dict(), "z": self.z,
                "height": self.height, "motion": str(self.motion), "colour": list(self.colour),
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
