"""The MuJoCo chain against closed forms and the Cosserat-rod reference (SoRoSim statics): the
reference files read as their README says, point loads land where they act (a moment at a hinge
point split across it), the chain matches the reference on a subset of shapes, and a chain whose
stiffness is off by 10 % does not."""

import math

import numpy as np
import pytest

from continuum_mj.reference.cosserat import REFERENCE as DATA
from continuum_mj.reference.cosserat import RODS, Statics, errors, load_statics, solve


@pytest.fixture(scope="module")
def references():
    return {name: load_statics(DATA / rod.file) for name, rod in RODS.items()}


def test_the_reference_files_read_as_documented(references):
    for name, statics in references.items():
        rod = RODS[name]
        assert len(statics) == 500 and statics.positions.shape == (500, 14, 3)
        np.testing.assert_allclose(np.linalg.norm(statics.gravity, axis=1), 9.81, atol=2e-3)
        assert statics.arc[0] == 0 and statics.arc[-1] == pytest.approx(rod.length)
        assert np.all(np.diff(statics.arc) >= 0) and statics.arc[7] == pytest.approx(rod.length / 2)
        # Stations keep their arc-length spacing (an inextensible rod): chord <= arc between them.
        chords = np.linalg.norm(np.diff(statics.positions, axis=1), axis=-1)
        assert np.all(chords <= np.diff(statics.arc) + 2e-4)
        np.testing.assert_allclose(statics.positions[:, 0], 0.0, atol=1e-9)  # clamped at the origin


def _loads(rod, tip_force=(0, 0, 0), mid_moment=(0, 0, 0)):
    """One shape of ``rod`` with only the given loads (gravity negligible), stations 0 ... L."""
    arc = np.linspace(0.0, rod.length, 14)
    zero = np.zeros((1, 3))
    return Statics(rod, arc, gravity=np.array([[0.0, 0.0, 1e-12]]), mid_force=zero, mid_moment=np.array([mid_moment]),
                   tip_force=np.array([tip_force]), tip_moment=zero, positions=np.zeros((1, 14, 3)))


def test_a_small_tip_force_bends_the_chain_as_euler_bernoulli():
    rod = RODS["spring_steel"]
    force = 1e-3  # N, along -y: deflection P L^3 / (3 EI), small against L
    tip = solve(_loads(rod, tip_force=(0.0, -force, 0.0)), 10)[0, -1]
    expected = force * rod.length ** 3 / (3 * rod.bending_stiffness)
    assert expected < 0.01 * rod.length
    assert tip[1] == pytest.approx(-expected, rel=2e-3) and abs(tip[2]) < 1e-9


@pytest.mark.parametrize("links", [5, 10])
def test_a_moment_at_a_hinge_point_bends_only_the_rod_before_it(links):
    """A pure moment at the middle: the first half an arc of radius EI / M, the second half straight
    on its tangent.  Split across the hinge point the chain meets it to second order; all on the
    link after the point (the first version) it missed by millimetres."""
    rod = RODS["spring_steel"]
    moment = 0.3 * rod.bending_stiffness / rod.length  # N m about z: the first half turns 0.15 rad
    tip = solve(_loads(rod, mid_moment=(0.0, 0.0, moment)), links)[0, -1]
    kappa, half = moment / rod.bending_stiffness, rod.length / 2
    angle = kappa * half
    arc_end = np.array([math.sin(angle) / kappa, (1 - math.cos(angle)) / kappa])
    expected = arc_end + half * np.array([math.cos(angle), math.sin(angle)])
    ds = half / links
    assert np.linalg.norm(tip[:2] - expected) < 0.2 * (kappa * ds) ** 2 * rod.length + 1e-6


@pytest.mark.parametrize("name", sorted(RODS))
def test_the_chain_matches_the_cosserat_reference_and_a_stiffer_one_does_not(references, name):
    statics = references[name].subset(range(0, 500, 50))  # 10 shapes across the file
    found = errors(statics, solve(statics, 10))
    assert found["tip"].mean() < 0.6e-3 and found["worst"].max() < 1.5e-3, (found["tip"].mean(), found["worst"].max())
    stiffer = errors(statics, solve(statics, 10, stiffness_scale=1.1))
    assert stiffer["tip"].mean() > 3 * 0.6e-3, stiffer["tip"].mean()


@pytest.mark.parametrize("edit, message", [
    (lambda rows: rows[:1] + rows[2:], "6 rows per shape"),
    (lambda rows: [rows[0].replace("gravity", "g")] + rows[1:], "expected the columns"),
    (lambda rows: rows[:5] + [rows[5].replace(rows[5].split(",")[5], "nan", 1)] + rows[6:], "NaN"),
    (lambda rows: rows[:5] + [rows[5].replace(rows[5].split(",")[5], "abc", 1)] + rows[6:], "not a number"),
])
def test_a_file_that_is_not_a_reference_is_one_line(tmp_path, edit, message):
    rows = (DATA / RODS["tpu"].file).read_text().splitlines()[:14]
    bad = tmp_path / "bad.csv"
    bad.write_text("\n".join(edit(rows)) + "\n")
    with pytest.raises(ValueError, match=message) as caught:
        load_statics(bad, RODS["tpu"])
    assert "\n" not in str(caught.value)
