"""Kinematics against closed forms written independently here."""

import numpy as np
import pytest

from continuum_mj import kinematics
from continuum_mj.kinematics import planar


def paper_eq3(kappa, lengths):
    """The paper's Eq. 3 as printed (divides by kappa; not valid at kappa = 0)."""
    omega = np.concatenate([[0.0], np.cumsum(kappa * lengths)])
    x = sum((np.cos(omega[k + 1]) - np.cos(omega[k])) / kappa[k] for k in range(len(kappa)))
    y = sum((np.sin(omega[k + 1]) - np.sin(omega[k])) / kappa[k] for k in range(len(kappa)))
    return np.array([x, y, omega[-1]])



@pytest.mark.parametrize("n", [1, 3, 7])
def test_forward_matches_eq3(rng, n):
    lengths = rng.uniform(0.05, 0.15, n)
    kappa = rng.uniform(-4, 16, (50, n))
    expected = np.array([paper_eq3(k, lengths) for k in kappa])
    np.testing.assert_allclose(kinematics.forward(kappa, lengths), expected, rtol=0, atol=1e-13)
    # One robot (1-D input) takes the scalar path: same numbers.
    np.testing.assert_allclose(kinematics.forward(kappa[0], lengths), expected[0], rtol=0, atol=1e-13)


def test_forward_batched_over_any_leading_dims(rng):
    kappa = rng.uniform(-4, 16, (4, 5, 3))
    out = kinematics.forward(kappa, 0.1)
    assert out.shape == (4, 5, 3)
    np.testing.assert_allclose(out[2, 3], kinematics.forward(kappa[2, 3], 0.1), atol=1e-15)


def test_large_batches_use_threads_and_agree(rng):
    kappa = rng.uniform(-4, 16, (70000, 3))
    out = kinematics.forward(kappa, 0.1)
    idx = rng.integers(0, 70000, 20)
    np.testing.assert_allclose(out[idx], np.array([paper_eq3(k, np.full(3, 0.1)) for k in kappa[idx]]),
                               atol=1e-13)


def test_straight_robot_and_limit_at_zero():
    lengths = np.array([0.1, 0.2, 0.05])
    np.testing.assert_allclose(kinematics.forward(np.zeros(3), lengths), [0.0, 0.35, 0.0], atol=1e-16)
    # Section 2 straight after section 1 bent: the removable singularity's limit
    # (-l sin Omega, +l cos Omega) for the straight section.
    k1 = 5.0
    a = k1 * 0.1
    x1, y1 = (np.cos(a) - 1) / k1, np.sin(a) / k1
    expected = [x1 - 0.2 * np.sin(a), y1 + 0.2 * np.cos(a)]
    np.testing.assert_allclose(kinematics.forward([k1, 0.0], [0.1, 0.2])[:2], expected, atol=1e-15)


@pytest.mark.parametrize("tiny", [1e-12, 1e-10, 1e-8, 1e-6, 1e-4])
def test_tiny_curvature_is_continuous_through_zero(tiny):
    lengths = np.full(3, 0.1)
    base = np.array([3.0, 0.0, -2.0])
    at_zero = kinematics.forward(base, lengths)
    for sign in (+1, -1):
        kappa = base + sign * np.array([0.0, tiny, 0.0])
        # First-order change is J * dkappa: the difference is O(tiny), never a jump.
        diff = np.abs(kinematics.forward(kappa, lengths) - at_zero)
        assert diff.max() <= 0.11 * tiny + 1e-16  # |J| < 0.05 m per 1/m, d(theta) = l dkappa
        # And for tiny != 0 the printed Eq. 3 (fine away from 0) agrees to its own accuracy.
        if tiny >= 1e-4:
            np.testing.assert_allclose(kinematics.forward(kappa, lengths), paper_eq3(kappa, lengths),
                                       atol=1e-12)
    all_tiny = np.full(3, tiny)
    np.testing.assert_allclose(kinematics.forward(all_tiny, lengths), [0.0, 0.3, 0.0], atol=tiny)


def fd_jacobian(kappa, lengths, eps=1e-6):
    cols = []
    for j in range(kappa.shape[-1]):
        e = np.zeros(kappa.shape[-1])
        e[j] = eps
        cols.append((kinematics.forward(kappa + e, lengths)[..., :2]
                     - kinematics.forward(kappa - e, lengths)[..., :2]) / (2 * eps))
    return np.stack(cols, axis=-1)


@pytest.mark.parametrize("n", [1, 3, 7])
def test_jacobian_matches_finite_differences(rng, n):
    lengths = rng.uniform(0.05, 0.15, n)
    for kappa in list(rng.uniform(-4, 16, (20, n))) + [np.zeros(n), np.full(n, 1e-9)]:
        jac = kinematics.jacobian(kappa, lengths)
        fd = fd_jacobian(kappa, lengths)
        scale = np.abs(fd).max()
        assert np.abs(jac - fd).max() <= 1e-6 * scale


def test_jacobian_at_zero_closed_form():
    # Straight robot: bending section j moves the tip along -x by l_j (l_j/2 + rest beyond j).
    lengths = np.array([0.1, 0.2, 0.3])
    jac = kinematics.jacobian(np.zeros(3), lengths)
    beyond = np.array([0.5, 0.3, 0.0])
    np.testing.assert_allclose(jac[0], -lengths * (lengths / 2 + beyond), atol=1e-16)
    np.testing.assert_allclose(jac[1], 0.0, atol=1e-16)


def test_jacobian_batched(rng):
    kappa = rng.uniform(-4, 16, (6, 2, 3))
    jac = kinematics.jacobian(kappa, 0.1)
    assert jac.shape == (6, 2, 2, 3)
    np.testing.assert_allclose(jac[4, 1], kinematics.jacobian(kappa[4, 1], 0.1))


def test_backbone_preserves_arc_length(rng):
    lengths = np.array([0.1, 0.15, 0.05])
    kappa = rng.uniform(-4, 16, (10, 3))
    pts = kinematics.backbone(kappa, lengths, 400)
    assert pts.shape == (10, 3 * 400 + 1, 2)
    np.testing.assert_array_equal(pts[:, 0], 0.0)
    np.testing.assert_allclose(pts[:, -1], kinematics.forward(kappa, lengths)[:, :2], atol=1e-14)
    polyline = np.linalg.norm(np.diff(pts, axis=-2), axis=-1)
    # Chords of equal arc pieces: the polyline is shorter than the arc by O(h^2) only.
    np.testing.assert_allclose(polyline.sum(-1), lengths.sum(), rtol=1e-5)
    # Equal spacing in arc length: each chord within a section has the same length.
    per_section = polyline.reshape(10, 3, 400)
    np.testing.assert_allclose(per_section, np.broadcast_to(per_section[..., :1], per_section.shape), rtol=1e-9)
    # Straight robot: exactly equally spaced points on the y axis.
    straight = kinematics.backbone(np.zeros(3), lengths, 4)
    np.testing.assert_allclose(np.linalg.norm(np.diff(straight, axis=0), axis=-1).sum(), 0.3, atol=1e-15)


def test_backbone_rejects_bad_points():
    with pytest.raises(ValueError, match="points_per_section"):
        kinematics.backbone(np.zeros(3), 0.1, 0)


def test_inverse_finds_reachable_goals(rng):
    lengths = np.full(3, 0.1)
    for kappa in rng.uniform(-4, 16, (5, 3)):
        goal = kinematics.forward(kappa, lengths)[:2]
        found, residual = kinematics.inverse(goal, lengths, -4, 16)
        assert residual < 1e-7
        assert np.all((found >= -4) & (found <= 16))
        np.testing.assert_allclose(kinematics.forward(found, lengths)[:2], goal, atol=1e-7)
    # +x beyond what kappa >= -4 can bend to: unreachable.
    _, residual = kinematics.inverse([0.25, 0.0], lengths, -4, 16)
    assert residual > 0.01


def test_batched_and_one_robot_paths_agree(rng):
    lengths = rng.uniform(0.05, 0.15, 4)
    kappa = rng.uniform(-4, 16, (300, 4))
    batched = kinematics.forward(kappa, lengths)
    one_by_one = np.array([kinematics.forward_one(k.tolist(), lengths.tolist()) for k in kappa])
    np.testing.assert_allclose(batched, one_by_one, rtol=0, atol=1e-15)
    columns = kinematics.forward_columns(np.ascontiguousarray(kappa.T), lengths)
    np.testing.assert_array_equal(columns, batched.T)
    np.testing.assert_array_equal(kinematics.forward_columns(kappa.T, lengths, angle=False), batched.T[:2])


def test_fast_trig_is_within_one_ulp_and_independent_of_batching(rng):
    import math

    from continuum_mj import fastmath

    angles = rng.uniform(-8, 8, 5003)
    sin, cos = fastmath.sin_cos(angles)
    exact_sin = np.array([math.sin(a) for a in angles])
    exact_cos = np.array([math.cos(a) for a in angles])
    assert np.all(np.abs(sin - exact_sin) <= np.spacing(np.abs(exact_sin)))
    assert np.all(np.abs(cos - exact_cos) <= np.spacing(np.abs(exact_cos)))
    # An element's value does not depend on where it sits or how big the batch is.
    for start, size in [(0, 1), (7, 3), (100, 17), (999, 1000), (4000, 1003)]:
        part_sin, part_cos = fastmath.sin_cos(angles[start:start + size])
        np.testing.assert_array_equal(part_sin, sin[start:start + size])
        np.testing.assert_array_equal(part_cos, cos[start:start + size])
    np.testing.assert_array_equal(fastmath.sin(angles.reshape(1, -1, 1))[0, :, 0], sin)


def test_batched_results_do_not_depend_on_batch_size(rng):
    kappa = rng.uniform(-4, 16, (257, 3))
    whole = kinematics.forward(kappa, 0.1)
    for start, size in [(0, 1), (5, 2), (100, 57), (200, 57)]:
        np.testing.assert_array_equal(kinematics.forward(kappa[start:start + size], 0.1), whole[start:start + size])


def test_scalar_and_empty_inputs():
    assert kinematics.sinc(0.0) == 1.0
    np.testing.assert_allclose(kinematics.sinc(0.5), np.sin(0.5) / 0.5, rtol=1e-15)
    assert np.shape(kinematics.sinc(0.5)) == ()
    assert kinematics.forward(np.zeros((0, 3)), 0.1).shape == (0, 3)


def _refine_every_start_every_time(goals, kappa, lengths, kappa_min, kappa_max, iterations=60, model=planar):
    """`kinematics.refine` as first written: every start stepped at every iteration."""
    from continuum_mj.kinematics.solve import _damped_step

    kappa = np.array(kappa, dtype=np.float64)
    n, dims = kappa.shape[-1], goals.shape[-1]
    damping = np.full(kappa.shape[:2], 1e-3)
    err = model.goal_error(goals, kappa, lengths)
    cost = np.einsum("...i,...i->...", err, err)
    eye = np.eye(n)
    for _ in range(iterations):
        jac = model.goal_jacobian(kappa, lengths, dims)
        step = _damped_step(jac, err, damping, eye)
        held = ((kappa <= kappa_min) & (step < 0)) | ((kappa >= kappa_max) & (step > 0))
        if held.any():
            step = np.where(held, 0.0, _damped_step(jac * ~held[..., None, :], err, damping, eye))
        trial = np.clip(kappa + step, kappa_min, kappa_max)
        trial_err = model.goal_error(goals, trial, lengths)
        trial_cost = np.einsum("...i,...i->...", trial_err, trial_err)
        better = trial_cost < cost
        kappa = np.where(better[..., None], trial, kappa)
        err = np.where(better[..., None], trial_err, err)
        cost = np.where(better, trial_cost, cost)
        damping = np.clip(np.where(better, damping * 0.3, damping * 10.0), 1e-9, 1e3)
    return kappa, cost


@pytest.mark.parametrize("case", ["point", "pose", "boxes", "spatial"])
def test_refine_spends_work_only_where_it_can_change_something_with_the_same_numbers(rng, case):
    """The solver skips the starts that are done and re-evaluates only the Jacobians that moved:
    bit for bit the solver that steps every start every time (kept above as the reference)."""
    from continuum_mj.kinematics import spatial

    model = spatial if case == "spatial" else planar
    n = 3 * model.COMPONENTS
    lengths = np.array([0.1, 0.1, 0.1])
    goals = model.forward(rng.uniform(-4, 16, (40, n)), lengths)[..., :model.DIMS]
    if case == "pose":
        goals = planar.forward(rng.uniform(-4, 16, (40, n)), lengths)
        goals[::3] += 0.05  # some out of reach
    lo, hi = -4.0, 16.0
    if case == "boxes":  # each goal in its own box, reachable inside it
        lo = rng.uniform(-4, 4, (40, 1, n))
        hi = lo + rng.uniform(2, 12, (40, 1, n))
        goals = planar.tip((lo + (hi - lo) * rng.random((40, 1, n)))[:, 0], lengths)
    starts = lo + (hi - lo) * rng.random((40, 12, n))
    fast = kinematics.refine(goals[:, None, :], starts, lengths, lo, hi, model=model)
    reference = _refine_every_start_every_time(goals[:, None, :], starts, lengths, lo, hi, model=model)
    every = kinematics.refine(goals[:, None, :], starts, lengths, lo, hi, model=model, skip_done=False)
    for a, b, c in zip(fast, reference, every):
        assert a.shape == b.shape == c.shape and np.array_equal(a, b) and np.array_equal(c, b)
    assert np.mean(reference[1] < 1e-12) > 0.5  # most starts converge: the skipping is exercised


def test_each_robot_its_own_lengths_is_each_robot_alone():
    # A randomised batch: backbone, section ends and Jacobian take (B, N) lengths, one robot a row.
    rng = np.random.default_rng(3)
    kappa = rng.uniform(-10.0, 10.0, (5, 3))
    lengths = rng.uniform(0.08, 0.12, (5, 3))
    for model in (lambda k, l: kinematics.backbone(k, l, 6), kinematics.section_ends, kinematics.jacobian):
        batch = model(kappa, lengths)
        for row in range(5):
            np.testing.assert_allclose(batch[row], model(kappa[row], lengths[row]), rtol=0, atol=1e-15)
