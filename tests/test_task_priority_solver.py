"""Tests of drake_polish.systems.task_priority_solver.TaskPrioritySolver (eqs. 6-7)."""

import numpy as np
import pytest

from drake_polish.core.task_priority import prioritized_solve
from drake_polish.systems.task_priority_solver import TaskPrioritySolver


def solve(system, tasks):
    context = system.CreateDefaultContext()
    for i, (A, b) in enumerate(tasks, start=1):
        system.GetInputPort(f"A_{i}").FixValue(context, np.asarray(A, float).reshape(-1))
        system.GetInputPort(f"b_{i}").FixValue(context, np.asarray(b, float))
    qddot = system.GetOutputPort("qddot_command").Eval(context).copy()
    sigma_min = system.GetOutputPort("level1_min_singular_value").Eval(context)[0]
    return qddot, sigma_min


def test_three_tasks_by_hand():
    """x1 = [1,0,0]; level 2 uses joint 2 to reach x1+x2 = 3; level 3 sets only joint 3."""
    system = TaskPrioritySolver([1, 1, 3], num_joints=3)
    tasks = [([[1.0, 0, 0]], [1.0]),            # x_1 = 1
             ([[1.0, 1.0, 0]], [3.0]),          # x_1 + x_2 = 3 → x_2 = 2
             (np.eye(3), [5.0, 5.0, 5.0])]      # only x_3 is free: x_3 = 5
    qddot, sigma_min = solve(system, tasks)
    np.testing.assert_allclose(qddot, [1.0, 2.0, 5.0], atol=1e-12)
    assert sigma_min == pytest.approx(1.0, rel=1e-14)


def test_lower_priority_task_cannot_disturb_a_higher_one():
    """Conflicting tasks: the first holds exactly, the second only in its null space."""
    system = TaskPrioritySolver([1, 2], num_joints=2)
    qddot, _ = solve(system, [([[1.0, 1.0]], [2.0]), (np.eye(2), [10.0, 0.0])])
    # x_1 = [1, 1]; N_1 = ½[[1, -1], [-1, 1]] = (A_2 N_1)⁺;
    # x = [1, 1] + N_1·([10, 0] - [1, 1]) = [1, 1] + [5, -5] = [6, -4], still x1 + x2 = 2
    np.testing.assert_allclose(qddot, [6.0, -4.0], atol=1e-12)


def test_rcond_drops_small_singular_values():
    """Section 7's tolerance: singular values below rcond·σ_max are zeroed (rcond 0.01)."""
    tasks = [(np.diag([1.0, 0.005]), [1.0, 1.0])]
    qddot, sigma_min = solve(TaskPrioritySolver([2], num_joints=2), tasks)
    np.testing.assert_allclose(qddot, [1.0, 0.0], atol=1e-12)
    assert sigma_min == pytest.approx(0.005, rel=1e-12)
    qddot, _ = solve(TaskPrioritySolver([2], num_joints=2, rcond=0.001), tasks)
    np.testing.assert_allclose(qddot, [1.0, 200.0], rtol=1e-12)


def test_controller_shaped_tasks_equal_core_prioritized_solve():
    """Tasks of 3, 3 and 7 rows on 7 joints give core.prioritized_solve's q̈c (the solver's
    faster recursion agrees to rounding)."""
    rng = np.random.default_rng(11)
    tasks = [(rng.normal(size=(3, 7)), rng.normal(size=3)),
             (rng.normal(size=(3, 7)), rng.normal(size=3)),
             (np.eye(7), rng.normal(size=7))]
    qddot, sigma_min = solve(TaskPrioritySolver([3, 3, 7]), tasks)
    np.testing.assert_allclose(qddot, prioritized_solve(tasks, 0.01), rtol=0, atol=1e-12)
    assert sigma_min == pytest.approx(np.linalg.svd(tasks[0][0], compute_uv=False)[-1],
                                      rel=1e-12)


def test_ports_are_read_in_priority_order():
    """Swapping the two tasks' ports changes q̈c as swapping them in the core call does."""
    rng = np.random.default_rng(12)
    t1 = (rng.normal(size=(3, 7)), rng.normal(size=3))
    t2 = (rng.normal(size=(6, 7)), rng.normal(size=6))  # 9 rows on 7 joints: they conflict
    a, _ = solve(TaskPrioritySolver([3, 6]), [t1, t2])
    b, _ = solve(TaskPrioritySolver([6, 3]), [t2, t1])
    np.testing.assert_allclose(a, prioritized_solve([t1, t2]), rtol=0, atol=1e-12)
    np.testing.assert_allclose(b, prioritized_solve([t2, t1]), rtol=0, atol=1e-12)
    assert not np.allclose(a, b)


def test_level1_min_singular_value_by_hand():
    """level1_min_singular_value is the smallest singular value of A_1 (3 x 7): 0.5 here."""
    A1 = np.zeros((3, 7))
    A1[0, 0], A1[1, 3], A1[2, 6] = 3.0, -2.0, 0.5
    _, sigma_min = solve(TaskPrioritySolver([3, 7]), [(A1, np.zeros(3)), (np.eye(7), np.zeros(7))])
    assert sigma_min == pytest.approx(0.5, rel=1e-14)


def test_level1_min_singular_value_is_zero_for_a_rank_deficient_A1():
    """A rank-deficient A_1 (Section 4.4's abort condition) reports a zero singular value."""
    A1 = np.zeros((3, 7))
    A1[0, 0] = 1.0
    A1[1, 0] = 2.0
    A1[2, 2] = 1.0
    _, sigma_min = solve(TaskPrioritySolver([3]), [(A1, np.zeros(3))])
    assert sigma_min == pytest.approx(0.0, abs=1e-14)


def test_no_task_raises():
    """A solver with no task raises ValueError."""
    with pytest.raises(ValueError):
        TaskPrioritySolver([])
