"""The joint interface table: the play it gives against the ISO 286 limits read by hand."""
import pytest

from cadgen.design import load_design
from cadgen.design.joints import interfaces, joint_play
from cadgen.design.tables import fitted


def test_hoeken_play_at_the_three_bases():
    d = load_design("designs/hoeken.toml")  # H7/g6, pin 4 mm, shaft 6 mm
    # ISO 286-2, over 3 up to and including 6 mm (pin and shaft): H7 = 0..+12 um, g6 = -12..-4 um
    worst = joint_play(d, "least_material")
    assert worst["A"] == pytest.approx(2 * 0.024 / 2)
    assert worst["T"] == pytest.approx(0.024 / 2)
    assert worst["A0"] == pytest.approx(2 * 0.024 / 2)
    least = joint_play(d, "maximum_material")
    assert least["B"] == pytest.approx(0.004)
    bore, pin = fitted(d.hardware, 4.0)
    assert joint_play(d, "mean")["B0"] == pytest.approx(bore - pin)


def test_cardan_joints_and_roles():
    d = load_design("designs/cardan.toml")
    itf = interfaces(d)
    assert [(i.joint, i.member) for i in itf] == [("O", "base"), ("O", "carrier"), ("A", "carrier"),
                                                  ("A", "planet"), ("T", "tracer_plate")]
    assert {i.role for i in itf if i.joint != "T"} == {"turning"}
    assert not any(i.interferes for i in itf)


def test_a_transition_fit_interferes_at_maximum_material():
    d = load_design("designs/hoeken.toml", overrides={"hardware.fit": "H7/k6"})
    a = [i for i in interfaces(d) if i.joint == "A"][0]
    # k6 over 3..6 mm: +1..+9 um; H7 0..+12: the pin can be 9 um larger than its bore
    assert a.min_clearance == pytest.approx(-0.009)
    assert a.interferes
    with pytest.raises(ValueError, match="basis"):
        joint_play(d, "middle")
