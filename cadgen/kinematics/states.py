"""The named discrete states of the kinematics: the four-bar branch and the state of a pose.

Knows only the standard library (enum). The enums travel inside kinematics and analysis where
strings travelled before; their JSON text is unchanged: :class:`PoseState` is a ``StrEnum``
(its value is the text), :class:`Branch` is an ``IntEnum`` (its value is the sign sigma used
in the loop solution, its :attr:`Branch.label` the text "open" / "crossed").
"""
from __future__ import annotations

from enum import IntEnum, StrEnum

__all__ = ["Branch", "PoseState"]


class Branch(IntEnum):
    """Assembly branch of a four-bar: sigma = sign(cross(B0 - A, B - A)).

    OPEN = +1, CROSSED = -1. ``str()`` and :attr:`label` give "open" / "crossed".
    """

    OPEN = 1
    CROSSED = -1

    @property
    def label(self) -> str:
        return self.name.lower()

    def __str__(self) -> str:
        return self.label

    @classmethod
    def parse(cls, value) -> "Branch":
        """'open' / 'crossed' / +1 / -1 (or a Branch) -> Branch; ValueError otherwise."""
        if isinstance(value, str):
            for member in cls:
                if value == member.label:
                    return member
        elif value in (1, -1):
            return cls(int(value))
        raise ValueError(f"branch must be 'open' or 'crossed', got {value!r}")


class PoseState(StrEnum):
    """What holds at one pose of a moving plane (the ``state`` of a pose in analyze's JSON).

    REGULAR: every invariant defined. POLE_AT_PIVOT_A0 / _B0 (four-bars): the velocity pole
    lies on a ground pivot; the fields stay defined. The degenerate states leave the pole-based
    fields undefined: UNASSEMBLED (the loop does not close), TOGGLE (derivatives undefined),
    TRANSLATION (omega = 0: the pole at infinity), INFLECTION_DEGENERATE (a_P = 0: the
    inflection circle shrinks to the pole).
    """

    REGULAR = "regular"
    POLE_AT_PIVOT_A0 = "pole_at_pivot_A0"
    POLE_AT_PIVOT_B0 = "pole_at_pivot_B0"
    TRANSLATION = "translation"
    TOGGLE = "toggle"
    INFLECTION_DEGENERATE = "inflection_degenerate"
    UNASSEMBLED = "unassembled"

    @property
    def degenerate(self) -> bool:
        """True where the pole-based invariants do not exist."""
        return self in _DEGENERATE


_DEGENERATE = frozenset({PoseState.UNASSEMBLED, PoseState.TOGGLE, PoseState.TRANSLATION,
                         PoseState.INFLECTION_DEGENERATE})
