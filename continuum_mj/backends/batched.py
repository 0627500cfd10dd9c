"""Many robots at once, behind one batched contract.

`KinematicBatch` advances B constant-curvature robots in one numpy call per
step (no per-robot Python loop).  `MujocoBatch` holds B `MujocoBackend`s (or B of any
backend built on it with one model, ``robots=``: the tendon robots of `continuum_mj.robots.backend`) and
runs their physics together with `mujoco.rollout` on native threads, which
is how evaluation runs many MuJoCo episodes together.

Both offer: ``reset(indices, kappa)``, ``step(kappa_rate)`` for all robots, and
the readouts ``tip_position`` (B, 2), ``tip_angle`` (B,), ``kappa`` (B, N), ``kappa_cmd`` (B, N),
``failed`` (B,) bool and ``failures`` (B,) (None or the reason).  Readouts are
arrays the batch never modifies afterwards (read-only views or new arrays), so
callers may keep them without copying.
"""

from __future__ import annotations

import os
from typing import Any

import mujoco
import numpy as np
from mujoco import rollout

from continuum_mj import kinematics
from continuum_mj.backends.base import CommandIntegrator, planar_only
from continuum_mj.backends.mujoco_backend import MujocoBackend
from continuum_mj.backends.mujoco_model import build_model, config_from
from continuum_mj.backends.plant import Plant
from continuum_mj.spec import RobotSpec


def _check_batch(name: str, values: np.ndarray, shape: tuple[int, ...]) -> np.ndarray:
    values = np.asarray(values, dtype=np.float64)
    if values.shape != shape:
        raise ValueError(f"{name} must have shape {shape}, got {values.shape}")
    if not np.isfinite(values).all():
        raise ValueError(f"{name} must be finite")
    return values


def _frozen(values: np.ndarray) -> np.ndarray:
    values.flags.writeable = False
    return values


class KinematicBatch:
    """B exact constant-curvature robots advanced together.

    The state is kept sections-first, (N, B), the layout `kinematics.forward_columns`
    works in, and is replaced (never modified) on every step and reset: the
    readouts are read-only transposed views that stay valid, so nothing is copied.

    With ``plant=True`` each robot is a randomised one (`continuum_mj.backends.plant`):
    ``kappa_cmd`` is the command the policy integrated, ``kappa`` the shape the plant took,
    the tip that shape's with the robot's own section lengths; `reset` then takes each
    robot's drawn parameters (`continuum_mj.backends.randomization.draw`).
    """

    name = "kinematic"

    def __init__(self, spec: RobotSpec, num_robots: int, plant: bool = False):
        self.spec = spec
        self.num_robots = int(num_robots)
        self._integrator = CommandIntegrator(spec)
        self._lengths = spec.lengths_array
        self.plant = Plant(spec, self.num_robots) if plant else None
        self._model = kinematics.model_of(spec)
        self._set(np.zeros((spec.n_curvatures, self.num_robots)))
        self.failures = np.full(self.num_robots, None, dtype=object)
        self.failed = _frozen(np.zeros(self.num_robots, dtype=bool))  # the exact model never fails

    def _set(self, kappa_cols: np.ndarray, tip_cols: np.ndarray | None = None,
             shape_cols: np.ndarray | None = None) -> None:
        self._kappa_cols = _frozen(kappa_cols)
        self._shape_cols = self._kappa_cols if shape_cols is None else _frozen(shape_cols)
        if tip_cols is None:
            lengths = self._lengths if self.plant is None else self.plant.lengths
            tip_cols = self._model.forward_columns(self._shape_cols, lengths, angle=False)
        self._tip_cols = _frozen(tip_cols)

    def reset(self, indices: np.ndarray, kappa: np.ndarray, params: dict[str, np.ndarray] | None = None) -> None:
        new = np.asarray(kappa, dtype=np.float64).reshape(-1, self.spec.n_curvatures).T
        kappa_cols = self._kappa_cols.copy()
        kappa_cols[:, indices] = new
        if self.plant is not None:
            if params is None:
                raise ValueError("a randomised robot needs its parameters at reset (randomization.draw)")
            self.plant.reset(indices, new, params)
            self._set(kappa_cols, shape_cols=self.plant.shape.copy())
            return
        tip_cols = self._tip_cols.copy()
        tip_cols[:, indices] = self._model.forward_columns(new, self._lengths, angle=False)
        self._set(kappa_cols, tip_cols)

    def step(self, kappa_rate: np.ndarray) -> None:
        rate = _check_batch("kappa_rate", kappa_rate, (self.num_robots, self.spec.n_curvatures))
        # rate.T made contiguous first: the integrator's output takes its input's layout.
        rate_cols = np.ascontiguousarray(rate.T)
        command = self._integrator.advance(self._kappa_cols, rate_cols)
        self._set(command, shape_cols=None if self.plant is None else self.plant.step(rate_cols))

    @property
    def tip_position(self) -> np.ndarray:
        return self._tip_cols.T

    @property
    def kappa(self) -> np.ndarray:
        return self._shape_cols.T

    def set_obstacles(self, indices: np.ndarray, centres: np.ndarray) -> None:
        """Nothing to place: on the exact model the task checks collisions analytically."""

    def backbone(self, points_per_section: int = 10) -> np.ndarray:
        """(B, N * points_per_section + 1, dims) m: points on each robot's arcs (its own lengths)."""
        lengths = self._lengths if self.plant is None else self.plant.lengths.T
        return self._model.backbone(self._shape_cols.T, lengths, points_per_section)

    @property
    def tip_angle(self) -> np.ndarray:
        """(B,) rad: the sum of the sections' bending angles, with each robot's own lengths (planar)."""
        planar_only(self.spec, "the tip angle")
        lengths = self._lengths[:, None] if self.plant is None else self.plant.lengths
        return (self._shape_cols * lengths).sum(axis=0)

    @property
    def kappa_cmd(self) -> np.ndarray:
        return self._kappa_cols.T

    def robot_lengths(self, index: int) -> np.ndarray:
        """Robot ``index``'s section lengths (its own, when randomised)."""
        return self._lengths.copy() if self.plant is None else self.plant.lengths[:, index].copy()

    def get_state(self) -> dict[str, Any]:
        return {"kappa": self._kappa_cols.copy(), "plant": None if self.plant is None else self.plant.get_state()}

    def set_state(self, state: dict[str, Any]) -> None:
        command = np.array(state["kappa"], dtype=np.float64).reshape(self._kappa_cols.shape)
        if self.plant is None:
            self._set(command)
        else:
            self.plant.set_state(state["plant"])
            self._set(command, shape_cols=self.plant.shape.copy())

    def close(self) -> None:
        pass


class MujocoBatch:
    """B MuJoCo robots (one model, B MjData), their physics stepped together by `mujoco.rollout`.

    Each control period: every robot sets its controls (`MujocoBackend.begin_step`),
    one ``rollout`` call runs all robots' physics steps on ``threads`` native
    threads (no Python, no GIL between physics steps), then every robot takes
    its new state back and finishes the period (`MujocoBackend.end_step`).  The
    physics is the same ``mj_step`` sequence as stepping each robot alone, so
    results are identical to the one-by-one path (tested).  Chosen by
    measurement over a Python thread pool calling ``mj_step`` per robot (the
    previous design): 200 episodes' physics took 10.5-11.5 s against 13.4 s
    on the same 2 threads, the per-robot Python no longer competing for the GIL.

    MuJoCo resets a data whose state goes bad (mjWARN_BADQACC etc.); inside a
    rollout that shows as a simulation time short of the expected one, and the
    robot is marked failed as when stepped alone.  A failed robot stays frozen
    until reset.
    """

    name = "mujoco"
    _STATE = mujoco.mjtState.mjSTATE_FULLPHYSICS

    def __init__(self, spec: RobotSpec, num_robots: int, config: Any = None, threads: int | None = None, *,
                 robots: list[MujocoBackend] | None = None):
        self.spec = spec
        self.num_robots = int(num_robots)
        self.config = config_from(config)
        if robots is None:
            model = build_model(spec, self.config)
            robots = [MujocoBackend(spec, self.config, model=model, data=mujoco.MjData(model))
                      for _ in range(self.num_robots)]
        elif len(robots) != self.num_robots or any(robot.model is not robots[0].model for robot in robots):
            raise ValueError(f"robots= must be {self.num_robots} backends of one model")
        self.model = model = robots[0].model
        self.robots = robots
        self.threads = max(1, threads or min(self.num_robots, os.cpu_count() or 1))
        self._rollout = rollout.Rollout(nthread=self.threads)
        self._scratch = [mujoco.MjData(model) for _ in range(self.threads)]  # rollout's working data
        self._substeps = self.robots[0].n_substeps
        size = mujoco.mj_stateSize(model, self._STATE)
        self._state = np.empty((self.num_robots, size))
        # The controls, and each robot's obstacle positions (mocap), held for the whole period.
        self._control_spec = mujoco.mjtState.mjSTATE_CTRL | (mujoco.mjtState.mjSTATE_MOCAP_POS if model.nmocap else 0)
        self._control = np.empty((self.num_robots, 1, mujoco.mj_stateSize(model, self._control_spec)))
        self._trajectory = np.empty((self.num_robots, self._substeps, size))

    def reset(self, indices: np.ndarray, kappa: np.ndarray) -> None:
        indices = np.asarray(indices).reshape(-1)
        kappa = np.asarray(kappa).reshape(len(indices), self.spec.n_curvatures)
        for i, k in zip(indices.tolist(), kappa):
            self.robots[i].reset(k)

    def set_obstacles(self, indices: np.ndarray, centres: np.ndarray) -> None:
        """Robots ``indices`` get obstacles at ``centres`` (len(indices), K, 2) from their next reset."""
        for i, c in zip(np.asarray(indices).reshape(-1).tolist(), np.asarray(centres)):
            self.robots[i].set_obstacles(c)

    def backbone(self, points_per_section: int = 10) -> np.ndarray:
        """(B, N * points_per_section + 1, dims) m: points along each chain (`MujocoBackend.backbone`)."""
        return np.array([robot.backbone(points_per_section) for robot in self.robots])

    def hold(self, kappa: np.ndarray) -> None:
        """Every robot commanded its row of ``kappa`` at once, shapes kept (`MujocoBackend.hold`)."""
        for robot, k in zip(self.robots, np.asarray(kappa).reshape(self.num_robots, self.spec.n_curvatures)):
            robot.hold(k)

    def step(self, kappa_rate: np.ndarray) -> None:
        rate = _check_batch("kappa_rate", kappa_rate, (self.num_robots, self.spec.n_curvatures))
        model, state = self.model, self._state
        healthy = [i for i, robot in enumerate(self.robots) if robot.failure is None]
        if not healthy:  # (an empty rollout crashes MuJoCo 4.0.1)
            return
        for i in healthy:
            robot = self.robots[i]
            robot.begin_step(rate[i])
            mujoco.mj_getState(model, robot.data, state[i], self._STATE)
            mujoco.mj_getState(model, robot.data, self._control[i, 0], self._control_spec)
        if len(healthy) == self.num_robots:
            trajectory = self._rollout.rollout(model, self._scratch, state, self._control, nstep=self._substeps,
                                               state=self._trajectory, control_spec=self._control_spec)[0]
        else:
            trajectory = self._rollout.rollout(model, self._scratch, state[healthy], self._control[healthy],
                                               nstep=self._substeps, control_spec=self._control_spec)[0]
        final = trajectory[:, -1]
        # time is the state's first entry; a MuJoCo reset mid-period leaves it short
        expected = state[healthy, 0] + self._substeps * model.opt.timestep
        short = final[:, 0] < expected - 0.5 * model.opt.timestep
        for row, i in enumerate(healthy):
            robot = self.robots[i]
            mujoco.mj_setState(model, robot.data, final[row], self._STATE)
            robot.end_step(("reset by MuJoCo after an instability (bad qpos/qvel/qacc)",) if short[row] else ())

    def get_state(self) -> dict[str, Any]:
        return {"robots": [robot.get_state() for robot in self.robots]}

    def set_state(self, state: dict[str, Any]) -> None:
        if len(state["robots"]) != self.num_robots:
            raise ValueError(f"a state of {len(state['robots'])} robots for a batch of {self.num_robots}")
        for robot, robot_state in zip(self.robots, state["robots"]):
            robot.set_state(robot_state)

    @property
    def built_from(self):
        """What the robots' one model was built from (`MujocoBackend.built_from`)."""
        return self.robots[0].built_from

    @property
    def physics(self) -> dict[str, Any]:
        """The physics the robots run (`MujocoBackend.physics`)."""
        return self.robots[0].physics

    @property
    def failures(self) -> np.ndarray:
        return np.array([robot.failure for robot in self.robots], dtype=object)

    @property
    def failed(self) -> np.ndarray:
        return np.array([robot.failure is not None for robot in self.robots])

    @property
    def tip_position(self) -> np.ndarray:
        return np.array([robot.tip_position for robot in self.robots])

    @property
    def kappa(self) -> np.ndarray:
        return np.array([robot.kappa for robot in self.robots])

    @property
    def tip_angle(self) -> np.ndarray:
        return np.array([robot.tip_angle for robot in self.robots])

    @property
    def kappa_cmd(self) -> np.ndarray:
        return np.array([robot.kappa_cmd for robot in self.robots])

    def close(self) -> None:
        if self._rollout is not None:
            self._rollout.close()
            self._rollout = None
