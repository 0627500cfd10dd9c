"""The MuJoCo model checked against closed-form kinematics, and its stability."""

import mujoco
import numpy as np
import pytest

from continuum_mj import RobotSpec, kinematics
from continuum_mj.backends.mujoco_backend import MujocoBackend, PhysicsDiverged
from continuum_mj.backends.mujoco_model import (
    JointLayout,
    MujocoConfig,
    build_model,
    rung_config,
)
from continuum_mj.ladder import NAMES as RUNG_NAMES

ROBOT = RobotSpec()


def settle_to(backend, target, seconds=1.0):
    """Command ``target`` as a step (bypassing the rate limit) and let the robot settle."""
    m, d = backend.model, backend.data
    d.act[:] = backend._actuator_values(target)
    mujoco.mj_step(m, d, round(seconds / m.opt.timestep))
    mujoco.mj_forward(m, d)


@pytest.mark.parametrize("rung", ["ideal", "default"])
def test_static_tip_matches_forward_kinematics(rng, rung):
    backend = MujocoBackend(ROBOT, rung)
    worst = 0.0
    for target in rng.uniform(-4, 16, (100, 3)):
        backend.reset(np.zeros(3))
        settle_to(backend, target)
        expected = kinematics.forward(target, ROBOT.lengths_array)[:2]
        worst = max(worst, np.linalg.norm(backend.tip_position - expected))
    assert worst < 0.5e-3, f"worst static tip error {worst * 1e3:.3f} mm"


def posed_tip_error(links, kappa):
    """Tip of the chain posed with the layout, against the analytic tip."""
    model = build_model(ROBOT, rung_config("ideal", links_per_section=links))
    data = mujoco.MjData(model)
    layout = JointLayout.build(ROBOT, links)
    errors = []
    for k in kappa:
        data.qpos[:] = layout.joint_angles(k)
        mujoco.mj_kinematics(model, data)
        errors.append(np.linalg.norm(data.site("tip").xpos[:2] - kinematics.forward(k, 0.1)[:2]))
    return max(errors)


def test_static_error_shrinks_as_ds_squared(rng):
    kappa = rng.uniform(-4, 16, (50, 3))
    links = np.array([2, 5, 10, 20])
    errors = np.array([posed_tip_error(n, kappa) for n in links])
    assert np.all(np.diff(errors) < 0)
    slope = np.polyfit(np.log(1.0 / links), np.log(errors), 1)[0]
    assert 1.8 < slope < 2.2, f"error ~ ds^{slope:.2f}, errors {errors}"


def test_reset_pose_lies_on_the_arc():
    backend = MujocoBackend(ROBOT, "default")
    kappa = np.array([12.0, -3.0, 7.0])
    backend.reset(kappa)
    np.testing.assert_allclose(backend.kappa, kappa, atol=1e-12)
    np.testing.assert_allclose(backend.tip_angle, kappa.sum() * 0.1, atol=1e-12)
    # The link frames lie on the analytic backbone to within the chord error.
    exact = kinematics.backbone(kappa, 0.1, 10)
    np.testing.assert_allclose(backend.frame_points(), exact, atol=2e-4)
    assert backend.backbone(20).shape == (61, 2)


def settling_time(rung, step=8.0):
    backend = MujocoBackend(ROBOT, rung)
    m, d = backend.model, backend.data
    target = np.full(3, step)
    d.act[:] = backend._actuator_values(target)
    errors, times = [], []
    for _ in range(round(1.0 / m.opt.timestep)):
        mujoco.mj_step(m, d)
        errors.append(np.abs(backend.kappa - target).max() / step)
        times.append(d.time)
    outside = np.nonzero(np.array(errors) > 0.01)[0]
    return times[outside[-1] + 1] if len(outside) else 0.0


def test_tracking_settles_fast_on_ideal_and_is_reported_on_default():
    ideal = settling_time("ideal")
    assert ideal < 0.05, f"ideal settles to 1% in {ideal:.3f} s (control period 0.1 s)"
    default = settling_time("default")
    print(f"\n1% settling time after a curvature step of 8 1/m: ideal {ideal * 1e3:.0f} ms, "
          f"default {default * 1e3:.0f} ms")
    assert default < 0.5


@pytest.mark.parametrize("links, tolerance", [(10, 0.05), (40, 0.015)])
def test_mujoco_jacobian_agrees_with_closed_form(rng, links, tolerance):
    backend = MujocoBackend(ROBOT, rung_config("default", links_per_section=links))
    m, d = backend.model, backend.data
    jacp = np.zeros((3, m.nv))
    for kappa in rng.uniform(-4, 16, (20, 3)):
        backend.reset(kappa)
        mujoco.mj_jacSite(m, d, jacp, None, m.site("tip").id)
        # Chain rule: d tip / d kappa = d tip / d q . d q / d kappa (the layout).
        mj = jacp[:2] @ backend.layout.share
        exact = kinematics.jacobian(kappa, 0.1)
        rel = np.linalg.norm(mj - exact) / np.linalg.norm(exact)
        assert rel < tolerance


@pytest.mark.slow
@pytest.mark.parametrize("rung, links", [(p, 10) for p in RUNG_NAMES] + [("default", 2), ("default", 50)])
def test_ten_thousand_random_steps_are_stable(rung, links):
    backend = MujocoBackend(ROBOT, rung_config(rung, links_per_section=links), raise_on_failure=True)
    rng = np.random.default_rng(0)
    backend.reset(rng.uniform(-4, 16, 3))
    for _ in range(10_000):
        backend.step(rng.uniform(-1, 1, 3))
    assert backend.failure is None
    assert np.all(np.isfinite(backend.data.qpos))
    assert all(backend.data.warning[w].number == 0 for w in range(len(backend.data.warning)))
    assert np.all((backend.kappa_cmd >= -4) & (backend.kappa_cmd <= 16))


def test_blow_up_is_reported_not_returned():
    # An explicit integrator with a huge step cannot hold the stiff chain.
    config = rung_config("default", integrator="euler", timestep=0.02)
    backend = MujocoBackend(ROBOT, config)
    backend.reset(np.full(3, 5.0))
    for _ in range(50):
        if backend.failure:
            break
        backend.step(np.ones(3))
    assert backend.failure is not None and "diverged" in backend.failure
    with pytest.raises(PhysicsDiverged):
        backend.step(np.ones(3))


def test_env_truncates_on_blow_up():
    import gymnasium as gym

    env = gym.make("ContinuumReach-v0", backend="mujoco",
                   mujoco_options={"integrator": "euler", "timestep": 0.02})
    env.reset(seed=0)
    for _ in range(50):
        _, _, terminated, truncated, info = env.step(np.ones(3, np.float32))
        if truncated:
            break
    assert truncated and "diverged" in info["physics_failure"]


def test_gravity_bends_the_robot_and_payload_more():
    kappa = np.array([8.0, 4.0, 2.0])
    expected = kinematics.forward(kappa, 0.1)[:2]
    sag = {}
    for rung in ("default", "gravity", "payload"):
        backend = MujocoBackend(ROBOT, rung)
        backend.reset(kappa)
        sag[rung] = np.linalg.norm(backend.tip_position - expected)
    assert sag["default"] < 1e-4
    assert sag["gravity"] > 1e-3 and sag["payload"] > sag["gravity"]
    # It sags downward (-y).
    backend.reset(kappa)
    assert backend.tip_position[1] < expected[1]


def test_substeps_are_derived():
    assert rung_config("default").substeps(ROBOT) == round(0.1 / 0.01)
    assert MujocoConfig(timestep=0.001).substeps(ROBOT) == 100


@pytest.mark.parametrize("rung", ["default", "payload"])
def test_default_timestep_stays_close_to_a_fine_one(rung):
    """The 10 ms default against a 1 ms reference, same random actions: the time-discretisation
    error of the tip stays far below the 1 cm success tolerance (measured: 0.26 / 0.33 mm)."""
    def tips(timestep):
        backend = MujocoBackend(ROBOT, rung_config(rung, timestep=timestep))
        rng = np.random.default_rng(5)
        backend.reset(rng.uniform(-4, 16, 3))
        out = []
        for step in range(60):
            if step % 10 == 0:
                rate = rng.uniform(-1, 1, 3) * ROBOT.kappa_rate_max
            backend.step(rate)
            out.append(backend.tip_position)
        return np.array(out)

    coarse, fine = tips(rung_config(rung).timestep), tips(0.001)
    worst = np.abs(coarse - fine).max()
    assert 1e-6 < worst < 0.5e-3, f"tip differs from the 1 ms reference by {worst * 1e3:.3f} mm"


@pytest.mark.parametrize("kwargs, field", [
    (dict(links_per_section=0), "links_per_section"),
    (dict(links_per_section=51), "links_per_section"),
    (dict(radius=-1.0), "radius"),
    (dict(timestep=float("nan")), "timestep"),
    (dict(integrator="verlet"), "integrator"),
    (dict(gravity="sideways"), "gravity"),
    (dict(actuation="magic"), "actuation"),
])
def test_config_validation(kwargs, field):
    with pytest.raises(ValueError, match=field):
        MujocoConfig(**kwargs)


def test_every_element_is_named():
    model = build_model(ROBOT, rung_config("payload"))
    for objtype, count in [(mujoco.mjtObj.mjOBJ_BODY, model.nbody), (mujoco.mjtObj.mjOBJ_JOINT, model.njnt),
                           (mujoco.mjtObj.mjOBJ_GEOM, model.ngeom), (mujoco.mjtObj.mjOBJ_ACTUATOR, model.nu),
                           (mujoco.mjtObj.mjOBJ_TENDON, model.ntendon), (mujoco.mjtObj.mjOBJ_CAMERA, model.ncam),
                           (mujoco.mjtObj.mjOBJ_SITE, model.nsite)]:
        for i in range(1 if objtype == mujoco.mjtObj.mjOBJ_BODY else 0, count):
            assert mujoco.mj_id2name(model, objtype, i), (objtype, i)
    assert model.ncam >= 2


def test_dm_control_environment():
    from continuum_mj.envs.dm_env import load

    env = load("default", seed=3)
    timestep = env.reset()
    assert timestep.observation["observation"].shape == (9,)
    spec = env.action_spec()
    assert spec.shape == (3,)
    for _ in range(3):
        timestep = env.step(np.ones(3))
    assert env.physics.data.time == pytest.approx(0.3)
    assert np.isfinite(timestep.reward)
    np.testing.assert_allclose(env.physics.kappa(), env.physics.kappa_cmd(), atol=0.5)
