"""The joint interface table: the play it gives against the ISO 286 limits read by hand."""
import pytest

from cadgen.design import load_design
from cadgen.design.joints import interfaces, joint_play
from cadgen.design.tables import fitted


def test_hoeken_play_at_the_three_bases():
    d = load_design("designs/hoeken.toml")  # H7/g6 running, H7/p6 pressed, H7/k6 hub; 4 / 6 mm
    # ISO 286-2, over 3 up to and including 6 mm (pin and shaft): H7 = 0..+12 um, g6 = -12..-4 um,
    # p6 = +12..+20 um; over 3 up to and including 6 mm k6 = +1..+9 um (shaft 6 mm)
    worst = joint_play(d, "least_material")
    assert worst["A"] == pytest.approx(2 * 0.024 / 2)     # a floating pin: two running fits
    assert worst["T"] == pytest.approx(0.0)               # the stylus pressed: 12 - 12 = 0 um
    assert worst["B0"] == pytest.approx(0.024 / 2)        # pressed in the base, the walker runs
    # the shaft in the base's 626 ball bearing: ISO 5753-1 group N radial clearance 2..13 um;
    # the hub H7/k6: 12 - 1 = 11 um
    assert worst["A0"] == pytest.approx(0.013 / 2 + 0.011 / 2)
    assert joint_play(d, "maximum_material")["A0"] == pytest.approx(0.002 / 2)
    assert joint_play(load_design("designs/hoeken.toml", {"hardware.shaft_support": "plain"}),
                      "least_material")["A0"] == pytest.approx(0.024 / 2 + 0.011 / 2)
    least = joint_play(d, "maximum_material")
    assert least["B"] == pytest.approx(0.004)
    bore, pin = fitted(d.hardware, 4.0)
    assert joint_play(d, "mean")["A"] == pytest.approx(bore - pin)


def test_roles_per_joint_kind():
    """With machine elements the base pivot pin, the planet pin (in the carrier) and the stylus
    are pressed, the input hub sits on its shaft with the hub fit; "plain" keeps one fit."""
    d = load_design("designs/hoeken.toml")
    by = {(i.joint, i.member): i for i in interfaces(d)}
    assert (by[("B0", "base")].role, by[("B0", "base")].fit) == ("fixed", "H7/p6")
    assert by[("B0", "base")].interferes and by[("B0", "base")].max_clearance == pytest.approx(0.0)
    assert (by[("A0", "crank")].role, by[("A0", "crank")].fit) == ("fixed", "H7/k6")
    assert {by[k].role for k in [("A0", "base"), ("B0", "walker"), ("A", "crank"), ("A", "coupler"),
                                 ("B", "walker"), ("B", "coupler")]} == {"turning"}
    assert not any(i.interferes for i in interfaces(d) if i.role == "turning")
    p = load_design("designs/hoeken.toml", {"hardware.joint": "plain"})
    assert {i.fit for i in interfaces(p)} == {"H7/g6", "ball bearing 626"}
    p = load_design("designs/hoeken.toml", {"hardware.joint": "plain", "hardware.shaft_support": "plain"})
    assert {i.fit for i in interfaces(p)} == {"H7/g6"}


def test_cardan_joints_and_roles():
    d = load_design("designs/cardan.toml")
    itf = interfaces(d)
    assert [(i.joint, i.member) for i in itf] == [("O", "base"), ("O", "carrier"), ("A", "carrier"),
                                                  ("A", "planet"), ("T", "tracer_plate")]
    roles = {(i.joint, i.member): i.role for i in itf}
    assert [k for k, r in roles.items() if r == "fixed"] == [("O", "carrier"), ("A", "carrier"),
                                                             ("T", "tracer_plate")]
    assert not any(i.interferes for i in itf if i.role == "turning")


def test_a_transition_fit_interferes_at_maximum_material():
    d = load_design("designs/hoeken.toml", overrides={"hardware.fit": "H7/k6"})
    a = [i for i in interfaces(d) if i.joint == "A"][0]
    # k6 over 3..6 mm: +1..+9 um; H7 0..+12: the pin can be 9 um larger than its bore
    assert a.min_clearance == pytest.approx(-0.009)
    assert a.interferes
    with pytest.raises(ValueError, match="basis"):
        joint_play(d, "middle")
