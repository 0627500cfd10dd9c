"""The open-loop MuJoCo chain against closed-form beam physics, and the new physics knobs.

Euler-Bernoulli cantilever (tip deflection under a uniform load, first bending
frequency), the large-deflection elastica under a tip load (solved with
scipy), mass independent of the discretisation, Coulomb hysteresis of the
tendon friction and the first-order actuator lag.
"""

import math

import mujoco
import numpy as np
import pytest
from scipy.integrate import solve_bvp

from continuum_mj import RobotSpec
from continuum_mj.backends.mujoco_backend import MujocoBackend
from continuum_mj.backends.mujoco_model import MujocoConfig, build_model, rung_config

ROBOT = RobotSpec()
L = ROBOT.total_length
EI = 0.02
# Open loop, no gravity from the config (the tests set a transverse gravity themselves).
OPEN = dict(feedback_gain=0.0, feedback_damping=0.0, gravity="none")


def settled_tip(config: MujocoConfig, gravity_x: float, seconds: float = 4.0) -> np.ndarray:
    """Tip of the straight-commanded open-loop chain at rest under gravity along -x."""
    backend = MujocoBackend(ROBOT, config)
    backend.model.opt.gravity[:] = [-gravity_x, 0.0, 0.0]
    backend.reset(np.zeros(3))
    mujoco.mj_step(backend.model, backend.data, round(seconds / backend.model.opt.timestep))
    assert np.abs(backend.data.qvel).max() < 1e-5, "not at rest"
    mujoco.mj_kinematics(backend.model, backend.data)
    return backend.tip_position


@pytest.mark.parametrize("extra", [{}, dict(material="niti_tdcr", tip_mass=0.01)])
def test_mass_and_its_first_moment_do_not_depend_on_links(extra):
    masses, moments = [], []
    for links in (1, 2, 5, 10, 20, 50):
        config = rung_config("default", links_per_section=links, **extra)
        model = build_model(ROBOT, config)
        data = mujoco.MjData(model)
        mujoco.mj_kinematics(model, data)  # straight robot along +y
        masses.append(model.body_subtreemass[0])
        moments.append(float(model.body_mass @ data.xipos[:, 1]))
    expected = rung_config("default", **extra).total_mass(ROBOT)
    np.testing.assert_allclose(masses, expected, rtol=1e-6)
    np.testing.assert_allclose(moments, moments[-1], rtol=1e-6)
    # The first moment of a uniform rod plus disks and payload, computed by hand.
    config = rung_config("default", **extra)
    disks = sum(config.disk_mass * (0.1 * k + 0.1 * j / config.disks_per_section)
                for k in range(3) for j in range(1, config.disks_per_section + 1))
    np.testing.assert_allclose(moments[0], config.line_density * L * L / 2 + disks + config.tip_mass * L,
                               rtol=1e-6)


def test_cantilever_tip_deflection_matches_euler_bernoulli():
    """Uniform transverse load w: tip deflection w L^4 / (8 EI), converging as links grow."""
    g = 0.6  # m/s^2 transverse: a deflection of about 1 % of L, the linear regime
    errors = {}
    for links in (2, 5, 10, 20):
        config = rung_config("default", links_per_section=links, bending_stiffness=EI, **OPEN)
        w = config.line_density * g
        expected = w * L**4 / (8 * EI)
        errors[links] = abs(-settled_tip(config, g)[0] - expected) / expected
    print("\ncantilever tip deflection, relative error vs w L^4/8EI:",
          {k: f"{v:.2%}" for k, v in errors.items()})
    assert errors[10] < 0.03
    assert errors[20] < errors[10] < errors[5] < errors[2]


def test_first_bending_frequency_matches_the_cantilever():
    """omega_1 = 1.8751^2 sqrt(EI / (rho L^4)), undamped free vibration at 1 ms."""
    config = rung_config("default", bending_stiffness=EI, damping_time=0.0, timestep=0.001, **OPEN)
    backend = MujocoBackend(ROBOT, config)
    m, d = backend.model, backend.data
    backend.reset(np.zeros(3))
    d.qpos[:] = backend.layout.joint_angles(np.full(3, 0.3))  # a small bend, then release
    xs = []
    for _ in range(3000):
        mujoco.mj_step(m, d)
        xs.append(d.site_xpos[backend._tip_site, 0])
    xs = np.array(xs) - np.mean(xs)
    crossings = np.flatnonzero(np.diff(np.sign(xs)) > 0) * m.opt.timestep
    measured = 2 * math.pi / np.diff(crossings).mean()
    expected = 1.875104069**2 * math.sqrt(EI / (config.line_density * L**4))
    print(f"\nfirst bending frequency: {measured / 2 / math.pi:.3f} Hz, closed form {expected / 2 / math.pi:.3f} Hz")
    assert abs(measured - expected) / expected < 0.03


def elastica_tip(load: float, ei: float, length: float) -> np.ndarray:
    """Tip of a cantilever (straight along +y) under a tip force (-load, 0), exact elastica.

    theta' = M / EI, M' = -load cos(theta) (moment of the tip force), theta(0) = 0, M(L) = 0;
    x' = -sin(theta), y' = cos(theta) from the base."""
    def rhs(s, y):
        theta, moment, _, _ = y
        return np.vstack([moment / ei, -load * np.cos(theta), -np.sin(theta), np.cos(theta)])

    def bc(a, b):
        return np.array([a[0], b[1], a[2], a[3]])

    s = np.linspace(0, length, 101)
    guess = np.zeros((4, s.size))
    guess[3] = s
    solution = solve_bvp(rhs, bc, s, guess, tol=1e-10, max_nodes=100000)
    assert solution.success
    return solution.sol(length)[2:]


def test_large_deflection_matches_the_elastica():
    """Tip load with P L^2 / EI = 3 (the tip swings through ~45 degrees), converging with links."""
    g = 9.81
    mass = 3 * EI / L**2 / g
    expected = elastica_tip(mass * g, EI, L)
    assert -expected[0] > 0.15 * L  # a large deflection indeed
    errors = {}
    for links in (2, 5, 10, 20):
        config = rung_config("default", links_per_section=links, bending_stiffness=EI, line_density=1e-6,
                               tip_mass=mass, damping_time=0.3, **OPEN)
        errors[links] = np.linalg.norm(settled_tip(config, g, seconds=6.0) - expected) / L
    print("\nelastica tip error / L:", {k: f"{v:.3%}" for k, v in errors.items()})
    assert errors[10] < 0.005
    assert errors[20] < errors[10] < errors[5] < errors[2]


def test_tendon_friction_makes_a_hysteresis_band_of_two_friction_over_ei():
    """Quasi-static up-down ramp of the open-loop section: Coulomb friction F on the tendon
    holds the section anywhere within kappa_cmd +- F / EI."""
    friction = 0.02
    config = rung_config("default", bending_stiffness=EI, tendon_friction=friction, **OPEN)
    backend = MujocoBackend(ROBOT, config)
    backend.reset(np.zeros(3))
    up, down = [], []
    for sign, record in ((1.0, up), (-1.0, down)):
        for _ in range(400):
            backend.step(np.full(3, 0.25 * sign))
            record.append((backend.kappa_cmd[0], backend.kappa[0]))
    up, down = np.array(up), np.array(down)
    at = lambda rows, c: np.interp(c, *rows[np.argsort(rows[:, 0])].T)  # noqa: E731
    band = at(down, 5.0) - at(up, 5.0)
    print(f"\nhysteresis band at kappa_cmd = 5: {band:.3f} 1/m (2 F / EI = {2 * friction / EI:.3f})")
    assert band == pytest.approx(2 * friction / EI, rel=0.1)
    # Without friction the band is only the ramp's viscous lag.
    free = MujocoBackend(ROBOT, config.replace(tendon_friction=0.0))
    free.reset(np.zeros(3))
    for _ in range(200):
        free.step(np.full(3, 0.25))
    assert abs(free.kappa[0] - free.kappa_cmd[0]) < 0.1 * friction / EI


def test_actuator_lag_is_first_order():
    """A held step of the command: the applied input follows 1 - exp(-t / tau) exactly."""
    tau = 0.1
    backend = MujocoBackend(ROBOT, rung_config("default", actuator_lag=tau, **OPEN))
    backend.reset(np.zeros(3))
    target = np.array([3.0, 0.0, 0.0])
    backend.hold(np.zeros(3))
    backend.data.ctrl[:] = target  # the command jumps; the input lags
    for step in range(1, 4):
        mujoco.mj_step(backend.model, backend.data, backend.n_substeps)
        t = step * ROBOT.dt
        np.testing.assert_allclose(backend.data.act, target * (1 - math.exp(-t / tau)), rtol=1e-9, atol=1e-12)
    # And through the Backend contract: one step at full rate commands 0.1 1/m, applied with the lag.
    backend.reset(np.zeros(3))
    backend.step(np.array([1.0, 0.0, 0.0]))
    assert backend.kappa_cmd[0] == pytest.approx(0.1)
    assert backend.data.act[0] == pytest.approx(0.1 * (1 - math.exp(-ROBOT.dt / tau)), rel=1e-9)


@pytest.mark.parametrize("kwargs, message", [
    (dict(tip_mass=-0.01), r"tip_mass must be a number >= 0 \(kg\)"),
    (dict(tendon_friction=float("nan")), "tendon_friction must be a number"),
    (dict(line_density=0.0), r"line_density must be a number > 0 \(kg/m\)"),
    (dict(disks_per_section=2.5), "disks_per_section must be an integer"),
    (dict(actuator_lag="fast"), "actuator_lag must be a number"),
    (dict(damping_time=True), "damping_time must be a number"),
    (dict(material="unobtainium"), "unknown material 'unobtainium'"),
    (dict(wobble=1), r"unknown physics key\(s\) \['wobble'\]"),
])
def test_bad_physics_values_name_the_field_and_range(kwargs, message):
    with pytest.raises(ValueError, match=message):
        rung_config("default", **kwargs)


def test_materials_fill_fields_and_explicit_fields_win():
    niti = rung_config("default", material="niti_tdcr")
    assert niti.bending_stiffness == pytest.approx(1.018e-2, rel=1e-3)
    assert niti.disks_per_section == 5 and niti.disk_mass == pytest.approx(2e-4)
    stiffer = rung_config("default", material="niti_tdcr", bending_stiffness=0.05)
    assert stiffer.bending_stiffness == 0.05 and stiffer.line_density == niti.line_density
    # The realistic rung is built on it.
    assert rung_config("realistic").bending_stiffness == niti.bending_stiffness
