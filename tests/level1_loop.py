"""A Level 1 law in a loop on a spring, its Context stepped by hand (the tests of the force
laws following a varying Fz,ref: a ramp and a step).

Three joints whose rows of Jn are the tool's z, ωx, ωy (so the task-priority solver's
q̈ = b1/Kc is the law's `acceleration` output); the contact a spring of the design
stiffness along z (Fz = -k·depth: pressing makes Fz more negative, s = -1) and torsional
springs about x, y; the joints follow the integrated velocity exactly.
"""

import numpy as np

from drake_polish.core.force_laws import NOMINAL_CONTACT_STIFFNESS

N = 3
JN = np.zeros((6, N))
JN[2:5, :] = np.eye(3)
K = np.asarray(NOMINAL_CONTACT_STIFFNESS, float)
TS = 0.02


def ramp(t, t0=1.0, t1=3.0, f0=-15.0, f1=-25.0):
    """Fz,ref: f0 until t0, linear to f1 at t1, then f1 (N)."""
    return f0 + (f1 - f0) * min(max((t - t0) / (t1 - t0), 0.0), 1.0)


def step(t, t0=1.0, f0=-15.0, f1=-20.0):
    return f0 if t < t0 else f1


def run_loop(system, reference=None, seconds=6.0, gain=None, press=15.0):
    """Fz at every tick (N) and Fz,ref there, from rest at `press` N: `reference(t)` feeds
    the input fz_ref (its value and its backward difference, as ReferencePath gives
    them), None leaves the system on its constant."""
    context = system.CreateDefaultContext()
    q = np.array([press / K[0], 0.0, 0.0])
    qdot = np.zeros(N)
    forces, references = [], []
    for k in range(int(round(seconds / TS))):
        t = k * TS
        wrench = np.array([0.0, 0.0, -K[0] * max(q[0], 0.0), -K[1] * q[1], -K[2] * q[2],
                           0.0])
        system.GetInputPort("wrench").FixValue(context, wrench)
        system.GetInputPort("Jn").FixValue(context, JN.reshape(-1))
        system.GetInputPort("arm_state").FixValue(context, np.concatenate([q, qdot]))
        if gain is not None:
            system.GetInputPort("switching_gain").FixValue(context, np.asarray(gain, float))
        if reference is not None:
            value = reference(t)
            rate = (value - reference(t - TS)) / TS
            system.GetInputPort("fz_ref").FixValue(context, np.array([value, rate]))
            references.append(value)
        else:
            references.append(system.config.fz_ref)
        a = system.GetOutputPort("acceleration").Eval(context).copy()
        context.get_mutable_discrete_state().SetFrom(
            system.EvalUniquePeriodicDiscreteUpdate(context))
        q = q + qdot * TS
        qdot = qdot + a * TS
        forces.append(wrench[2])
    return np.array(forces), np.array(references)
