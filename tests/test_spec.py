import math

import pytest

from continuum_mj import RobotSpec


def test_defaults_match_the_paper():
    spec = RobotSpec()
    assert spec.n_sections == 3
    assert spec.lengths == (0.1, 0.1, 0.1)
    assert (spec.kappa_min, spec.kappa_max) == (-4.0, 16.0)
    assert spec.kappa_rate_max == 1.0 and spec.dt == 0.1
    assert math.isclose(spec.total_length, 0.3)


def test_scalar_length_broadcasts_and_lists_are_kept():
    assert RobotSpec(n_sections=5, lengths=0.05).lengths == (0.05,) * 5
    assert RobotSpec(n_sections=2, lengths=[0.1, 0.2]).lengths == (0.1, 0.2)


def test_frozen():
    import dataclasses

    with pytest.raises(dataclasses.FrozenInstanceError):
        RobotSpec().dt = 0.2


@pytest.mark.parametrize("kwargs, field", [
    (dict(n_sections=0), "n_sections"),
    (dict(n_sections=2.5), "n_sections"),
    (dict(lengths=(0.1, -0.1, 0.1)), "lengths"),
    (dict(lengths=(0.1, 0.1)), "lengths"),
    (dict(lengths=float("nan")), "lengths"),
    (dict(kappa_min=16.0, kappa_max=-4.0), "kappa_min"),
    (dict(kappa_min=1.0, kappa_max=1.0), "kappa_min"),
    (dict(kappa_max=float("nan")), "kappa_max"),
    (dict(kappa_rate_max=0.0), "kappa_rate_max"),
    (dict(dt=-0.1), "dt"),
    (dict(dt=float("inf")), "dt"),
])
def test_invalid_values_name_the_field(kwargs, field):
    with pytest.raises(ValueError, match=field):
        RobotSpec(**kwargs)


def test_dict_round_trip_and_unknown_field():
    spec = RobotSpec(n_sections=2, lengths=(0.1, 0.2), kappa_min=-2)
    assert RobotSpec.from_dict(spec.to_dict()) == spec
    with pytest.raises(ValueError, match="unknown field"):
        RobotSpec.from_dict({"n_links": 3})


def test_check_kappa():
    spec = RobotSpec()
    with pytest.raises(ValueError, match="shape"):
        spec.check_kappa([0.0, 0.0])
    with pytest.raises(ValueError, match="finite"):
        spec.check_kappa([0.0, float("nan"), 0.0])
    with pytest.raises(ValueError, match="outside the curvature limits"):
        spec.check_kappa([0.0, 17.0, 0.0])
