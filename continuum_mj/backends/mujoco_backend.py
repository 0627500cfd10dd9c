"""The MuJoCo model behind the Backend contract."""

from __future__ import annotations

from typing import Any, Sequence

import mujoco
import numpy as np

from continuum_mj.backends.base import CommandIntegrator, check_kappa_rate, planar_only
from continuum_mj.backends.chain import ChainFrames
from continuum_mj.backends.mujoco_model import (
    JointLayout,
    MujocoConfig,
    build_model,
    config_from,
)
from continuum_mj.kinematics.planar import checked_points
from continuum_mj.spec import RobotSpec

# Warnings that mean the simulation state can no longer be trusted.
_FATAL_WARNINGS = np.array([
    mujoco.mjtWarning.mjWARN_BADQPOS,
    mujoco.mjtWarning.mjWARN_BADQVEL,
    mujoco.mjtWarning.mjWARN_BADQACC,
    mujoco.mjtWarning.mjWARN_BADCTRL,
], dtype=int)


class PhysicsDiverged(RuntimeError):
    """The MuJoCo simulation blew up (NaN/inf state or a MuJoCo instability warning)."""


class MujocoBackend:
    """The robot as an MJCF chain of hinged links with a curvature-tracking controller.

    One control period (`step`) sets the actuators' control to the curvature
    rate that takes the command from its value now to the clipped value at
    the end of the period (a ramp, so the reference is smooth), runs
    ``config.substeps(spec)`` physics steps in one MuJoCo call, then snaps the
    actuator activations to the exactly integrated command.  With an actuator
    lag (``config.actuator_lag > 0``) the control is the new command itself,
    held over the period, and the activation (the input actually applied)
    follows it through the first-order lag: it is physical state, never snapped.

    Readouts: measured curvature = bending angle of each section (sum of its
    hinge angles) / length; tip from the ``tip`` site; tip angle = sum of all
    hinge angles; backbone through the link frames.

    A blow-up sets `failure` (and raises `PhysicsDiverged` from `step` when
    ``raise_on_failure``); the state is not returned as data silently.

    ``model``/``data`` may be passed to drive a model owned elsewhere (the
    dm_control Physics); they must come from `build_model(spec, config)`.
    """

    name = "mujoco"

    def __init__(self, spec: RobotSpec | None = None, config: MujocoConfig | str | None = None,
                 *, raise_on_failure: bool = False, model: mujoco.MjModel | None = None,
                 data: mujoco.MjData | None = None):
        self.spec = spec or RobotSpec()
        self.config = config_from(config)
        self.model = model if model is not None else build_model(self.spec, self.config)
        self.data = data if data is not None else mujoco.MjData(self.model)
        self.layout = JointLayout.build(self.spec, self.config.links_per_section, self.config.spatial_joints)
        if self.model.nq != len(self.layout.names):
            raise ValueError(f"model has {self.model.nq} hinges, the layout expects {len(self.layout.names)}: "
                             "pass a model built from the same RobotSpec and MujocoConfig")
        self.n_substeps = self.config.substeps(self.spec)
        self.raise_on_failure = raise_on_failure
        self._integrator = CommandIntegrator(self.spec)
        self._lengths = self.spec.lengths_array
        self._entry_lengths = self.spec.curvature_lengths
        self._dims = self.spec.dims
        self._tip_site = self.model.site("tip").id
        n = self.config.links_per_section
        self.chain = ChainFrames(self.model, self.spec, n)  # where things are along the chain
        self._frame_bodies = self.chain.bodies
        self._joint_actuation = self.config.actuation == "joint"
        self._lagged = self.config.actuator_lag > 0
        self._kappa_cmd = np.zeros(self.spec.n_curvatures)
        self._failure: str | None = None
        self._time0 = 0.0
        self._obstacles = np.zeros((self.model.nmocap, 2))  # placed by set_obstacles
        self.reset(np.zeros(self.spec.n_curvatures))

    # -- control ---------------------------------------------------------
    def _actuator_values(self, kappa: np.ndarray) -> np.ndarray:
        """Actuator activations (or controls) for section values ``kappa``."""
        return self.layout.joint_angles(kappa) if self._joint_actuation else kappa

    def reset(self, kappa) -> None:
        kappa = self.spec.check_kappa(kappa)
        m, d = self.model, self.data
        mujoco.mj_resetData(m, d)
        self._place_obstacles()
        d.qpos[:] = self.layout.joint_angles(kappa)
        d.act[:] = self._actuator_values(kappa)
        if self._lagged:
            d.ctrl[:] = d.act  # the lag's input: the command, held
        self._kappa_cmd = kappa
        self._failure = None
        if self.config.settle_time > 0:
            # Hold the command until the loaded robot comes to rest.
            mujoco.mj_step(m, d, max(1, round(self.config.settle_time / m.opt.timestep)))
            d.qvel[:] = 0.0
            d.act[:] = self._actuator_values(kappa)
            self._check_health()
        d.time = 0.0
        mujoco.mj_forward(m, d)

    def set_obstacles(self, centres) -> None:
        """Place the model's obstacles (``MujocoConfig.obstacles``) at ``centres`` (K, 2) m, from
        the next `reset` on (the robot starts among them; they never move within an episode)."""
        centres = np.asarray(centres, dtype=np.float64).reshape(-1, 2)
        if centres.shape != self._obstacles.shape:
            raise ValueError(f"this model has {len(self._obstacles)} obstacles, got {len(centres)} centres")
        self._obstacles = centres.copy()

    def _place_obstacles(self) -> None:
        if len(self._obstacles):
            self.data.mocap_pos[:, :2] = self._obstacles
            self.data.mocap_pos[:, 2] = 0.0

    def hold(self, kappa) -> None:
        """Command ``kappa`` at once (a step, past the rate limit), keeping the present shape.

        For static studies (`continuum_mj.control.reachability`): the next `step` calls with zero
        rate let the robot settle under the new command."""
        kappa = self.spec.check_kappa(kappa)
        self._kappa_cmd = kappa
        self.data.act[:] = self._actuator_values(kappa)
        if self._lagged:
            self.data.ctrl[:] = self.data.act

    def begin_step(self, kappa_rate) -> None:
        """Set the controls for one period (dm_control's Task.before_step calls this)."""
        rate = check_kappa_rate(self.spec, kappa_rate)
        target = self._integrator.advance(self._kappa_cmd, rate)
        if self._lagged:
            self.data.ctrl[:] = self._actuator_values(target)
        else:
            self.data.ctrl[:] = self._actuator_values((target - self._kappa_cmd) / self.spec.dt)
        self._kappa_cmd_next = target

    def end_step(self, problems: Sequence[str] = ()) -> None:
        """Finish the period after the physics steps (dm_control's Task.after_step).

        ``problems``: instabilities the caller saw while stepping this data
        elsewhere (a batched rollout), reported like the ones found here.
        """
        self._kappa_cmd = self._kappa_cmd_next
        if not self._lagged:
            self.data.act[:] = self._actuator_values(self._kappa_cmd)
            self.data.ctrl[:] = 0.0
        # Positions of bodies and sites for the readouts; the full mj_forward is not needed.
        mujoco.mj_kinematics(self.model, self.data)
        self._check_health(problems)

    def step(self, kappa_rate, *, frames: int = 1, on_frame=None) -> None:
        """One control period.  With ``on_frame``, it is called ``frames`` times: after
        equal shares of the physics steps, the last one at the end of the period
        (smooth videos)."""
        if self._failure is not None:
            raise PhysicsDiverged(f"step() after a physics failure ({self._failure}); call reset()")
        self.begin_step(kappa_rate)
        if on_frame is None:
            mujoco.mj_step(self.model, self.data, self.n_substeps)
        else:
            shares = np.diff(np.linspace(0, self.n_substeps, max(1, frames) + 1).round().astype(int))
            for count in shares[:-1]:
                if count:
                    mujoco.mj_step(self.model, self.data, int(count))
                mujoco.mj_kinematics(self.model, self.data)
                on_frame()
            if shares[-1]:
                mujoco.mj_step(self.model, self.data, int(shares[-1]))
        self.end_step()
        if on_frame is not None:
            on_frame()

    def _check_health(self, problems: Sequence[str] = ()) -> None:
        d = self.data
        finite = np.isfinite(d.qpos).all() and np.isfinite(d.qvel).all()
        if not problems and finite and not d.warning.number[_FATAL_WARNINGS].any():  # the usual case, cheaply
            return
        problems = list(problems) + [mujoco.mjtWarning(w).name for w in _FATAL_WARNINGS if d.warning[w].number > 0]
        if not finite:
            problems.append("non-finite state")
        if problems:
            self._failure = f"MuJoCo simulation diverged at t={d.time:.3f} s: {', '.join(problems)}"
            if self.raise_on_failure:
                raise PhysicsDiverged(self._failure)

    # -- checkpoints -----------------------------------------------------
    _STATE = mujoco.mjtState.mjSTATE_INTEGRATION  # physics, controls and the solver's warm start

    def get_state(self) -> dict[str, Any]:
        """The simulation state and the command: `set_state` continues bit for bit."""
        physics = np.empty(mujoco.mj_stateSize(self.model, self._STATE))
        mujoco.mj_getState(self.model, self.data, physics, self._STATE)
        return {"physics": physics, "kappa_cmd": self._kappa_cmd.copy(), "failure": self._failure}

    def set_state(self, state: dict[str, Any]) -> None:
        physics = np.asarray(state["physics"], dtype=np.float64)
        if physics.shape != (mujoco.mj_stateSize(self.model, self._STATE),):
            raise ValueError("this MuJoCo state is from another model (other links, sections or physics)")
        mujoco.mj_setState(self.model, self.data, physics, self._STATE)
        self._kappa_cmd = np.array(state["kappa_cmd"], dtype=np.float64)
        self._failure = state["failure"]
        mujoco.mj_kinematics(self.model, self.data)  # the readouts

    # -- readouts --------------------------------------------------------
    @property
    def kappa(self) -> np.ndarray:
        return self.layout.section_curvature(self.data.qpos, self._entry_lengths)

    @property
    def kappa_cmd(self) -> np.ndarray:
        return self._kappa_cmd.copy()

    @property
    def built_from(self):
        """What the model was built from: the chain's `MujocoConfig` (a tendon robot's backend: its
        `RobotDescription`); what the static reachability search rebuilds it from."""
        return self.config

    @property
    def physics(self) -> dict[str, Any]:
        """The physics the model was built from (what an evaluation records): its fields."""
        return self.built_from.to_dict()

    @property
    def tip_position(self) -> np.ndarray:
        return self.data.site_xpos[self._tip_site, :self._dims].copy()

    @property
    def tip_angle(self) -> float:
        planar_only(self.spec, "the tip angle")
        return float(np.sum(self.data.qpos))

    @property
    def time(self) -> float:
        return float(self.data.time)

    @property
    def failure(self) -> str | None:
        return self._failure

    def frame_points(self) -> np.ndarray:
        """Link frame origins base to tip, shape (n_sections * links + 1, dims)."""
        return self.data.xpos[self._frame_bodies, :self._dims].copy()

    def backbone(self, points_per_section: int = 20) -> np.ndarray:
        """Points at equal arc-length fractions of each section, on the link chords."""
        points_per_section = checked_points(points_per_section)
        starts = np.concatenate([[0.0], np.cumsum(self._lengths)[:-1]])
        frac = np.arange(1, int(points_per_section) + 1) / int(points_per_section)
        wanted = np.concatenate([[0.0], (starts[:, None] + self._lengths[:, None] * frac).ravel()])
        return self.chain.points(self.data, wanted)[:, :self._dims]

    def close(self) -> None:
        pass
