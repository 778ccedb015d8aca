"""TaskPrioritySolver: eqs. (6)-(7) over any number of tasks."""

from typing import Sequence

import numpy as np
from pydrake.systems.framework import LeafSystem

from drake_polish.core.task_priority import DEFAULT_RCOND, prioritized_solve
from drake_polish.systems.timing import timed


class TaskPrioritySolver(LeafSystem):
    """q̈c from tasks A_i q̈c = b_i in priority order (recursive pseudoinverses, rcond 0.01).

    Input ports: A_1, b_1, ..., A_M, b_M (row-major A_i of task_rows[i] x num_joints).
    Output ports: qddot_command (num_joints); level1_min_singular_value (1): the smallest
        singular value of A_1 (its loss of full row rank is Section 4.4's abort condition).
    """

    def __init__(self, task_rows: Sequence[int], num_joints: int = 7,
                 rcond: float = DEFAULT_RCOND):
        super().__init__()
        if len(task_rows) == 0:
            raise ValueError("the solver needs at least one task")
        self._rows = [int(r) for r in task_rows]
        self._n = num_joints
        self._rcond = rcond
        self._ports = []
        for i, rows in enumerate(self._rows, start=1):
            A = self.DeclareVectorInputPort(f"A_{i}", rows * num_joints)
            b = self.DeclareVectorInputPort(f"b_{i}", rows)
            self._ports.append((A, b))
        self.DeclareVectorOutputPort("qddot_command", num_joints, self._calc_qddot)
        self.DeclareVectorOutputPort(
            "level1_min_singular_value", 1, self._calc_sigma_min,
            {self.input_port_ticket(self._ports[0][0].get_index())})

    def tasks(self, context):
        return [(A.Eval(context).reshape(rows, self._n), b.Eval(context))
                for (A, b), rows in zip(self._ports, self._rows)]

    @timed
    def _calc_qddot(self, context, output):
        output.SetFromVector(prioritized_solve(self.tasks(context), self._rcond))

    @timed
    def _calc_sigma_min(self, context, output):
        A1 = self._ports[0][0].Eval(context).reshape(self._rows[0], self._n)
        output.SetFromVector([np.linalg.svd(A1, compute_uv=False).min()])
