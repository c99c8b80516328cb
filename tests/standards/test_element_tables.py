"""Machine-element tables: bd_warehouse's data as read by cadgen.standards.elements, checked
against the standards' printed tables on a few sizes (values typed from the standards), and the
torque formulas against a hand computation."""
import math

import pytest

from cadgen.errors import ParameterError
from cadgen.standards import elements as el


@pytest.mark.parametrize("d1,s,d2,m,n", [
    # DIN 471:2011 table 1 (shaft d1: ring s, groove d2, groove width m (H13 min), land n min)
    (3, 0.4, 2.8, 0.5, 0.3), (4, 0.4, 3.8, 0.5, 0.3), (5, 0.6, 4.8, 0.7, 0.3),
    (6, 0.7, 5.7, 0.8, 0.5), (8, 0.8, 7.6, 0.9, 0.6), (10, 1.0, 9.6, 1.1, 0.6)])
def test_din471_groove(d1, s, d2, m, n):
    g = el.ring_groove(d1)
    assert (g.s, g.d2, g.m, g.n) == (s, d2, m, n)
    assert g.designation == f"DIN 471 {d1}x{s:g}"
    assert g.end_length == pytest.approx(m + n)
    assert g.d2 + g.d2_lo < g.groove_mean < g.d2


@pytest.mark.parametrize("d,b,h,t1,t2", [
    # DIN 6885-1:1968 table 1: shaft over 6 up to 8 -> 2 x 2, t1 1.2, t2 1.0; over 8 up to 10 ->
    # 3 x 3, t1 1.8, t2 1.4; over 10 up to 12 -> 4 x 4, t1 2.5, t2 1.8
    (6, 2, 2, 1.2, 1.0), (8, 2, 2, 1.2, 1.0), (10, 3, 3, 1.8, 1.4), (12, 4, 4, 2.5, 1.8)])
def test_din6885_key(d, b, h, t1, t2):
    k = el.parallel_key(d)
    assert (k.b, k.h, k.t1, k.t2) == (b, h, t1, t2)
    assert k.designation(10) == f"DIN 6885 A {b}x{h}x10"


def test_screws_nuts_washers_and_holes():
    # ISO 4762 M4: k = 4; dk max 7.00 (plain) / 7.22 (knurled: bd_warehouse lists the knurled head)
    assert el.screw_head("M4").k == 4.0 and el.screw_head("M4").dk == pytest.approx(7.22)
    assert el.screw_head("M2.5").k == 2.5
    # ISO 4032 M4: m 3.2, s 7; M6: m 5.2, s 10
    assert el.nut("M4") == (3.2, 7.0) and el.nut("M6") == (5.2, 10.0)
    # ISO 7089 M4: d1 4.3, d2 9, h 0.8 nominal (bd_warehouse: 0.9, the h max); M5: 5.3, 10, 1
    d1, d2, h = el.washer("M4")
    assert (d1, d2) == (4.3, 9.0) and 0.8 <= h <= 0.9
    # ISO 273 medium clearance: M4 4.5, M5 5.5; tap drill (ISO 2306, soft): M2.5 2.05, M3 2.5
    assert el.clearance_hole("M4") == 4.5 and el.clearance_hole("M5") == 5.5
    assert el.tap_drill("M2.5") == 2.05 and el.tap_drill("M3") == 2.5
    # basic minor diameter ISO 724: M3 (P 0.5) 2.459
    assert el.thread_minor("M3") == pytest.approx(2.459, abs=1e-3)


def test_standard_lengths_and_their_errors():
    assert el.standard_length("iso4762", "M4", 31.5, 45, "k") == 35
    assert el.key_lengths(2) == (6, 8, 10, 12, 14, 16, 18, 20)
    with pytest.raises(ParameterError, match=r"no ISO 4762 M4 length between 13 and 13\.5 mm.*: 10, 12, 16 mm") as e:
        el.standard_length("iso4762", "M4", 13, 13.5, "hardware.ring_bolt")
    assert e.value.param == "hardware.ring_bolt"
    with pytest.raises(ParameterError, match=r"4\.5 mm is not a DIN 471 shaft diameter \(nearest: 3, 4, 5 mm\)"):
        el.ring_groove(4.5, "hardware.pin_diameter")
    with pytest.raises(ParameterError, match=r"no DIN 6885.*nearest: 6"):
        el.parallel_key(5, "hardware.shaft_diameter")
    with pytest.raises(ParameterError, match=r"'M7' is not a metric coarse thread.*M5, M6, M8"):
        el.thread_of("M7", "hardware.set_screw")


def test_key_and_set_screw_torque_by_hand():
    k = el.parallel_key(6)
    # T = p (h - t1) (l - b) d/2 = 50 N/mm^2 x 0.8 mm x 8 mm x 3 mm = 960 N mm
    assert el.key_torque_capacity(k, 10, 50) == pytest.approx(0.96)
    # M3 test torque 0.9 N m, half of it: F = 450 N mm / (0.2 x 3 mm) = 750 N; T = 0.15 x 750 x 3
    T, F = el.set_screw_torque_capacity("M3", 6)
    assert F == pytest.approx(750.0) and T == pytest.approx(0.3375)
    assert math.isclose(T, 0.15 * 750 * 3 / 1000)
