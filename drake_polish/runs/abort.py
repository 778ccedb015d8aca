"""The logged values behind a supervisor's abort, for the reason a run's metrics give (a
one-process run's, runs.run, and a split run's, bridge.split)."""

import numpy as np

from drake_polish.systems.supervisor import AbortReason, SupervisorStatus


def abort_detail(log, times, t_abort, scenario) -> str:
    """The logged values behind a supervisor abort, for the reason line."""
    if times.size == 0:
        return ""
    k = int(np.clip(np.searchsorted(times, t_abort - 1e-9), 0, times.size - 1))
    F = log["wrench_seen"][:, k]
    status = SupervisorStatus(log["supervisor_status"][:, min(k + 1, times.size - 1)])
    reason = AbortReason(int(status.reason))
    cfg = scenario.supervisor
    n = log["arm_state"].shape[0] // 2
    q, qdot = log["arm_state"][:n, k], log["arm_state"][n:, k]
    details = {
        AbortReason.SINGULAR: lambda: (f" (smallest singular value "
                                       f"{log['level1_min_singular_value'][0, k]:.4g} < "
                                       f"{cfg.min_singular_value:g})"),
        AbortReason.FORCE: lambda: (f" (F = [{F[0]:.2f}, {F[1]:.2f}, {F[2]:.2f}] N at "
                                    f"t = {times[k]:.2f} s)"),
        AbortReason.TORQUE: lambda: (f" (torques [{F[3]:.3f}, {F[4]:.3f}, {F[5]:.3f}] N·m at "
                                     f"t = {times[k]:.2f} s)"),
        AbortReason.JOINT_POSITION: lambda: (f" (q = {np.round(q, 3).tolist()}, "
                                             f"q̇ = {np.round(qdot, 3).tolist()})"),
        AbortReason.CONTACT_LOST: lambda: (f" (|Fz| < {cfg.contact_force:g} N for more than "
                                           f"{cfg.contact_lost_time:g} s)"),
        AbortReason.NOT_REENGAGED: lambda: (f" (still re-approaching "
                                            f"{cfg.reengage_time:g} s after the contact was "
                                            f"lost)"),
        AbortReason.STALE_SENSOR: lambda: (f" (the reading did not change for "
                                           f"{cfg.stale_periods} periods)"),
        AbortReason.NOT_FOLLOWING: lambda: (
            f" (|q̇ - q̇c| up to {np.abs(qdot - log['qdot_sent'][:, k]).max():.2f} rad/s for "
            f"more than {cfg.tracking_error_time:g} s)"),
    }
    details[AbortReason.JOINT_VELOCITY] = details[AbortReason.JOINT_POSITION]
    return details[reason]() if reason in details else ""
