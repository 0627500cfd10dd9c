"""Off-screen rendering of the robot, on both backends, in one MuJoCo scene.

`SceneRenderer` owns a render-only copy of the MJCF chain.  Every frame poses
that chain from a backend's readouts: the MuJoCo backend's hinge angles, or,
for the kinematic backend, the hinge angles of the analytic shape (`mj_kinematics`
only, no physics).  So both backends look alike and differ only where the
physics differs.  Drawn on top: the goal (or the tracking task's moving
target) and its tolerance circle, the pose task's goal orientation as an arrow
(and the tip's own), the tracking task's path, the obstacle task's obstacles,
the tip's trail, on the MuJoCo
backend a translucent ghost of the analytic constant-curvature shape of the
commanded curvatures, and a text overlay (step, the task's errors, success).

Headless by default (`continuum_mj.gl`): EGL through Mesa, OSMesa as the
fallback, overridable with MUJOCO_GL.
"""

from __future__ import annotations

import os
from pathlib import Path
from typing import Sequence

import imageio.v2 as imageio
import mujoco  # MUJOCO_GL is settled by the package's __init__, which runs first (continuum_mj.gl)
import numpy as np  # noqa: E402
from PIL import Image, ImageDraw, ImageFont

from continuum_mj import kinematics  # noqa: E402
from continuum_mj.backends.mujoco_model import (  # noqa: E402
    OBSTACLE_RGBA,
    JointLayout,
    build_model_spec,
    rung_config,
)
from continuum_mj.defaults import HORIZON, TOLERANCE
from continuum_mj.gl import INSTALL_HINT, RenderingUnavailable, require_rendering
from continuum_mj.io import atomic_output
from continuum_mj.spec import RobotSpec  # noqa: E402

GOAL_RGBA = (0.85, 0.1, 0.1, 1.0)
TOLERANCE_RGBA = (0.85, 0.1, 0.1, 0.25)
# The commanded shape is a thin line, not a body: on the physical rungs, where it parts from
# the robot, it must not stand out more than the robot itself.
GHOST_RGBA = (0.45, 0.2, 0.75, 0.75)
TRAIL_RGBA = (0.1, 0.1, 0.1, 0.8)
PATH_RGBA = (0.85, 0.1, 0.1, 0.6)
TIP_ARROW_RGBA = (0.1, 0.1, 0.1, 0.9)
CAMERAS = ("overview", "tip_follow")
# Software GL pays for every geom, translucent ones most: keep the overlays lean.
TRAIL_SEGMENTS = 60
GHOST_POINTS_PER_SECTION = 4


class SceneRenderer:
    """RGB frames of the robot, the goal, the trail and the ghost."""

    def __init__(self, robot: RobotSpec | None = None, *, width: int = 640, height: int = 480,
                 camera: str = "overview", links_per_section: int = 10):
        require_rendering()
        self.robot = robot or RobotSpec()
        if camera not in CAMERAS:
            raise ValueError(f"camera must be one of {CAMERAS}, got {camera!r}")
        self.camera = camera
        for name, value in (("width", width), ("height", height)):
            if not isinstance(value, (int, np.integer)) or isinstance(value, bool) or value < 1:
                raise ValueError(f"{name} must be a whole number of pixels >= 1, got {value!r}")
        self.width, self.height = int(width), int(height)
        self._links = links_per_section
        self.model = self._build_scene()
        self.data = mujoco.MjData(self.model)
        self.layout = JointLayout.build(self.robot, links_per_section)
        try:
            self._renderer = mujoco.Renderer(self.model, self.height, self.width)
        except Exception as error:  # PyOpenGL/EGL raise several kinds when no GL is there
            raise RenderingUnavailable(INSTALL_HINT.format(gl=os.environ.get("MUJOCO_GL"), error=error)) from None
        self._goal_body = self.model.body("goal").mocapid[0]
        self.trail: list[np.ndarray] = []
        self.reset()

    def _build_scene(self) -> mujoco.MjModel:
        spec = build_model_spec(self.robot, rung_config("default", links_per_section=self._links))
        scale = self.robot.total_length
        spec.visual.global_.offwidth = max(self.width, 640)
        spec.visual.global_.offheight = max(self.height, 480)
        spec.visual.quality.offsamples = 0  # no multisampling: it multiplies the cost of software GL
        goal = spec.worldbody.add_body(name="goal", mocap=True, pos=[0, 0, 0])
        goal.add_geom(name="goal_marker", type=mujoco.mjtGeom.mjGEOM_SPHERE, size=[0.012 * scale, 0, 0],
                      rgba=list(GOAL_RGBA), contype=0, conaffinity=0, group=2)
        if self.robot.spatial:  # the tolerance as a translucent ball around the goal
            goal.add_geom(name="goal_tolerance", type=mujoco.mjtGeom.mjGEOM_SPHERE, size=[TOLERANCE, 0, 0],
                          rgba=list(TOLERANCE_RGBA), contype=0, conaffinity=0, group=2)
        else:
            goal.add_geom(name="goal_tolerance", type=mujoco.mjtGeom.mjGEOM_CYLINDER, size=[TOLERANCE, 0.0005, 0],
                          pos=[0, 0, -0.006], rgba=list(TOLERANCE_RGBA), contype=0, conaffinity=0, group=2)
        return spec.compile()

    def reset(self) -> None:
        self.trail = []
        self.path = None  # (P, 2) or (P, 3): a moving target's path (a recording's), drawn as a dotted line
        self.goal_angle = None  # rad: a pose goal's orientation, drawn as an arrow at the goal
        self.discs = np.zeros((0, 3))  # (K, 3): obstacles (x, y, radius), drawn as grey discs
        # What the legend calls the goal, the trail and the path (a replay draws a recording with them).
        self.names = {"goal": None, "trail": "tip trail", "path": "target path"}

    def set_tolerance(self, tolerance: float) -> None:
        self.model.geom("goal_tolerance").size[0] = tolerance

    # -- drawing ---------------------------------------------------------
    def pose(self, joint_angles: np.ndarray) -> None:
        self.data.qpos[:] = joint_angles
        mujoco.mj_kinematics(self.model, self.data)
        # Camera and light poses are not part of mj_kinematics; the tracking camera needs
        # the subtree centres of mass from mj_comPos.
        mujoco.mj_comPos(self.model, self.data)
        mujoco.mj_camlight(self.model, self.data)

    def joint_angles_of(self, backend) -> np.ndarray:
        """Hinge angles that show ``backend``'s current shape in this scene: the MuJoCo
        chain's own angles when it has this scene's links, else the analytic shape of
        its (measured) curvatures."""
        layout = getattr(backend, "layout", None)
        if layout is not None and len(layout.names) == self.model.nq:
            return np.asarray(backend.data.qpos).copy()
        return self.layout.joint_angles(backend.kappa)

    def draw(self, joint_angles: np.ndarray, goal: np.ndarray, *, ghost_kappa: np.ndarray | None = None,
             text: Sequence[str] = (), record_trail: bool = False) -> np.ndarray:
        self.data.mocap_pos[self._goal_body] = _in_space(goal[:self.robot.dims])
        self.pose(joint_angles)
        tip = self.data.site("tip").xpos.copy()
        if record_trail:
            self.trail.append(tip)
        renderer = self._renderer
        renderer.update_scene(self.data, camera=self.camera)
        scene = renderer.scene
        scene.flags[mujoco.mjtRndFlag.mjRND_SHADOW] = 0
        scene.flags[mujoco.mjtRndFlag.mjRND_REFLECTION] = 0
        self._add_trail(scene)
        self._add_path(scene)
        self._add_discs(scene)
        if self.goal_angle is not None:
            self._add_arrow(scene, goal[:2], self.goal_angle, GOAL_RGBA)
            tip_angle = float(np.sum(self.data.qpos))
            self._add_arrow(scene, tip[:2], tip_angle, TIP_ARROW_RGBA)
        if ghost_kappa is not None:
            self._add_ghost(scene, ghost_kappa)
        image = renderer.render().copy()
        if text:
            image = _overlay_text(image, text)
        return _overlay_legend(image, self.legend(ghost=ghost_kappa is not None))

    def legend(self, ghost: bool) -> list[tuple[tuple[float, ...], str]]:
        """(colour, words) of each overlay drawn in the frame, for the key at its foot."""
        cm = self.model.geom("goal_tolerance").size[0] * 100
        goal = self.names["goal"] or f"goal, {cm:g} cm tolerance {'ball' if self.robot.spatial else 'disc'}"
        items = [(GOAL_RGBA, goal)]
        if self.trail:
            items.append((TRAIL_RGBA, self.names["trail"]))
        if ghost:
            items.append((GHOST_RGBA, "commanded shape (constant curvature)"))
        if self.path is not None:
            items.append((PATH_RGBA, self.names["path"]))
        if len(self.discs):

            items.append((OBSTACLE_RGBA, "obstacles"))
        if self.goal_angle is not None:
            items.append((TIP_ARROW_RGBA, "tip and goal directions"))
        return items

    def _add_segment(self, scene, a, b, width, rgba, kind=mujoco.mjtGeom.mjGEOM_CAPSULE) -> None:
        """A capsule (``width`` = radius, m) or a line (``width`` in pixels) from a to b."""
        if scene.ngeom >= scene.maxgeom:
            return
        geom = scene.geoms[scene.ngeom]
        mujoco.mjv_initGeom(geom, kind, np.zeros(3), np.zeros(3), np.eye(3).ravel(), np.asarray(rgba, dtype=np.float32))
        mujoco.mjv_connector(geom, kind, width, np.asarray(a, float), np.asarray(b, float))
        scene.ngeom += 1

    def _add_trail(self, scene) -> None:
        # At most TRAIL_SEGMENTS line segments (software GL pays per geom): the trail is
        # decimated evenly, always ending at the newest point.
        points = self.trail
        if len(points) > TRAIL_SEGMENTS + 1:
            keep = np.linspace(0, len(points) - 1, TRAIL_SEGMENTS + 1).round().astype(int)
            points = [points[i] for i in keep]
        for a, b in zip(points[:-1], points[1:]):
            if np.linalg.norm(b - a) > 1e-6:
                self._add_segment(scene, a + [0, 0, 0.004], b + [0, 0, 0.004], 2.0, TRAIL_RGBA,
                                  kind=mujoco.mjtGeom.mjGEOM_LINE)

    def _add_path(self, scene) -> None:
        if self.path is None:
            return
        points = self.path
        if len(points) > TRAIL_SEGMENTS + 1:
            points = points[np.linspace(0, len(points) - 1, TRAIL_SEGMENTS + 1).round().astype(int)]
        if points.shape[1] == 2:  # a planar path, drawn just above the plane
            points = np.concatenate([points, np.full((len(points), 1), 0.002)], axis=1)
        for a, b in zip(points[:-1:2], points[1::2]):  # every other segment: a dotted line
            self._add_segment(scene, a, b, 1.5, PATH_RGBA, kind=mujoco.mjtGeom.mjGEOM_LINE)

    def _add_discs(self, scene) -> None:
        for x, y, radius in self.discs:
            if scene.ngeom >= scene.maxgeom:
                return
            mujoco.mjv_initGeom(scene.geoms[scene.ngeom], mujoco.mjtGeom.mjGEOM_CYLINDER,
                                np.array([radius, radius, 0.004]), np.array([x, y, 0.0]), np.eye(3).ravel(),
                                np.asarray(OBSTACLE_RGBA, dtype=np.float32))
            scene.ngeom += 1

    def _add_arrow(self, scene, at, angle: float, rgba) -> None:
        """An arrow of 15 % of the robot's length from ``at`` along the tangent at ``angle``
        (from +y, counter-clockwise)."""
        length = 0.15 * self.robot.total_length
        direction = np.array([-np.sin(angle), np.cos(angle), 0.0])
        start = np.array([at[0], at[1], 0.006])
        self._add_segment(scene, start, start + length * direction, 0.003, rgba, kind=mujoco.mjtGeom.mjGEOM_ARROW)

    def _add_ghost(self, scene, kappa: np.ndarray) -> None:
        # A thin line above the robot's plane: on the robot where the shapes agree, beside it
        # where the physics has moved the robot away from constant curvature.
        pts = kinematics.model_of(self.robot).backbone(kappa, self.robot.lengths_array, GHOST_POINTS_PER_SECTION)
        pts3 = pts if self.robot.spatial else np.concatenate([pts, np.full((len(pts), 1), 0.006)], axis=1)
        for a, b in zip(pts3[:-1], pts3[1:]):
            self._add_segment(scene, a, b, 2.5, GHOST_RGBA, kind=mujoco.mjtGeom.mjGEOM_LINE)

    def frame(self, env, record_trail: bool = False, label: str | None = None) -> np.ndarray:
        """The current frame of a `ContinuumEnv` (its ``render()``); ``label`` heads the caption."""
        backend, task = env.backend, env.task
        self.set_tolerance(task.tolerance)
        if task.needs_angle:
            self.goal_angle = float(env.goal[2])
        if self.path is None:
            self.path = task.path_points(env.goal, getattr(env, "horizon", HORIZON))
        self.discs = task.scene_discs(env.goal)
        ghost = backend.kappa_cmd if backend.name == "mujoco" else None
        step = int(round(backend.time / env.robot.dt))
        success, lines = task.judge(backend.tip_position, backend.tip_angle if task.needs_angle else None,
                                    env.goal, env.elapsed)
        return self.draw(self.joint_angles_of(backend), env.target, ghost_kappa=ghost, record_trail=record_trail,
                         text=self.caption(label or backend.name, step, lines, success))

    @staticmethod
    def caption(label: str, step: int, lines: Sequence[str], success: bool) -> list[str]:
        return [label, f"step {step}", *lines, "SUCCESS" if success else ""]

    def record_step(self, env) -> None:
        """Called by the env after each step so the trail has every control step."""
        self.trail.append(_in_space(env.backend.tip_position))

    def close(self) -> None:
        if self._renderer is not None:
            self._renderer.close()
            self._renderer = None

    def __del__(self):
        try:
            self.close()
        except Exception:
            pass


def _in_space(point) -> np.ndarray:
    """A point of the task space as a scene point: (x, y) in the plane z = 0, or (x, y, z)."""
    point = np.asarray(point, dtype=np.float64)
    return point if len(point) == 3 else np.array([point[0], point[1], 0.0])


def _overlay_text(image: np.ndarray, lines: Sequence[str]) -> np.ndarray:
    pil = Image.fromarray(image)
    draw = ImageDraw.Draw(pil)
    size = max(12, image.shape[0] // 30)
    font = _font(size)
    y = 6
    for line in lines:
        if line:
            draw.text((8, y), line, fill=(20, 20, 20), font=font)
        y += size + 4
    return np.asarray(pil)


def _overlay_legend(image: np.ndarray, items: Sequence[tuple[Sequence[float], str]]) -> np.ndarray:
    """A key along the frame's foot: a swatch in each overlay's colour and its name."""
    if not items:
        return image
    pil = Image.fromarray(image)
    draw = ImageDraw.Draw(pil)
    font = _font(max(10, image.shape[0] // 40))
    size = font.size if hasattr(font, "size") else 10
    x, y = 8, image.shape[0] - size - 8
    for rgba, words in items:
        colour = tuple(int(255 * c) for c in rgba[:3])
        draw.rectangle([x, y + size // 4, x + size, y + size // 4 + size // 2], fill=colour)
        x += size + 4
        draw.text((x, y), words, fill=(20, 20, 20), font=font)
        x += int(draw.textlength(words, font=font)) + 14
        if x > image.shape[1] - 40:  # next row, above
            x, y = 8, y - size - 4
    return np.asarray(pil)


def _font(size: int):
    try:
        return ImageFont.load_default(size=size)
    except TypeError:  # Pillow < 10.1 has one fixed-size default font
        return ImageFont.load_default()


def write_video(path: str | Path, frames: Sequence[np.ndarray], fps: float) -> Path:
    """mp4 (H.264 through imageio-ffmpeg) or gif, by suffix; written atomically."""
    path = Path(path)
    suffix = path.suffix.lower()
    if suffix not in (".mp4", ".gif"):
        raise ValueError(f"video format must be .mp4 or .gif, got {path.name!r}")
    if not len(frames):
        raise ValueError("no frames to write")
    shape = np.shape(frames[0])
    if len(shape) != 3 or shape[0] < 1 or shape[1] < 1:
        raise ValueError(f"video frames must be height x width x 3 images, got shape {shape}")
    with atomic_output(path) as tmp:
        if suffix == ".mp4":
            imageio.mimwrite(tmp, list(frames), fps=fps, codec="libx264", quality=7, macro_block_size=8,
                             ffmpeg_log_level="error")
        else:
            imageio.mimwrite(tmp, list(frames), duration=1000.0 / fps, loop=0)
        check_video(tmp)  # only a video that plays back replaces the target
    return path


def check_video(path: str | Path) -> tuple[int, ...]:
    """The shape of a written video's first frame, read back; a RuntimeError line if the file is
    empty or does not decode."""
    path = Path(path)
    if not path.stat().st_size:
        raise RuntimeError(f"the video written for {path.name} is empty")
    try:
        with imageio.get_reader(path) as reader:
            frame = reader.get_data(0)
    except Exception as error:  # the decoders raise several kinds
        raise RuntimeError(f"the video written for {path.name} does not decode ({type(error).__name__})") from None
    return frame.shape


