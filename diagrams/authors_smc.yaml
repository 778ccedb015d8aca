# The authors' sliding-mode run on the real Sawyer (sento86/sawyer_ws, the recording
# comp_data/SMC/real/real_SMC.bag, 30 s; most likely scripts/TCST17.py, read, not copied):
#   * 50 Hz loop (Ts = 20 ms), joint velocity commands, the velocity the integral of the
#     task-priority acceleration; no delay compensation.
#   * Level 1, FSG: their A = Ka·diag(dsigma_dp)·Jn with Ka = 0.15 and dsigma_dp = 2.0 on
#     z and 15 on the two torques; their b = U_plus·U_plus_map·sign(phi) with U_plus = 0.06
#     and U_plus_map = 0.35 on z, 12 on the torques; phi = sigma + Ka·Ka_map·dsigma/dt with
#     Ka_map = 1.3 on the torques (Kc = 0.195 there). The commanded acceleration is then
#     a_z = 0.021/(0.15·2) = 0.07 m/s² and a_rot = 0.72/(0.15·15) = 0.32 rad/s². Here
#     A1 = Kc·Jn and b1 = u+·W·sign(phi) (eq. 27), so the same accelerations are
#     u+·W_z = 0.15·0.07 = 0.0105 m/s (their "u_z = 0.35·0.06 = 0.021" divided by their
#     dsigma_dp = 2) and u+·W_rot = 0.195·0.32 = 0.0624 rad/s: u+ = 0.06, W = (0.175, 1.04,
#     1.04). Their in-plane force inequality (|Fxy| <= 18 N) never binds (|Fxy| ~ 3 N): left out.
#   * Fz,ref = -15 N; approach at 5 mm/s (their p_ref z lowered 0.005/50 per tick) until
#     |Fz| > 15 N.
#   * Level 2: a circle of 80 mm radius in 10.05 s (theta += 0.025 per tick, phase theta/2),
#     their Kp = 5 on the pose error and Kpd = 3 on its rate (K_T,p = 5, K_T,v = 3 here).
#   * Level 3: their Kq = 1 toward the start angles, Kqd = 0.5 on the joint speeds.
#   Both levels are underdamped by Section 6's own rule (damping ratios 0.67 and 0.25):
#   loading warns so, and the file keeps their gains.
#   * The plate on the table throughout (the recording has no lift).
# Not theirs: the start, the paper's q0 (the tool 14 mm above the plate; their script's start
# angles put the flange 42 mm higher above a plate whose height is not recorded), and the
# joint servo, sensor and contact (the station's: what the identification varies).
# The steady phase starts about 1 s after the press first reaches 15 N (at 2.8 s here), as
# the recording's statistics do (scripts/real_sawyer_bag.py: 5.8-29.8 s there).
kind: polishing
name: authors_smc
description: >-
  The authors' real-robot SMC run (TCST17.py): FSG, Ts 20 ms, Kc 0.15 / 0.195, u+·W 0.0105 m/s
  and 0.0624 rad/s, an 80 mm circle in 10.05 s, 30 s, the plate on the table.
seed: 1
duration: 30
controller:
  period: 0.02
  level1:
    kc: [0.15, 0.195, 0.195]
    fz_ref: -15.0
    approach_speed: 0.005
  switching_gain:
    law: FSG
    u_plus: 0.06
    weights: [0.175, 1.04, 1.04]
  level2:
    k_tv: 3.0
    k_tp: 5.0
    tracked_axes: [x, y, gamma]
  level3:
    k3v: 0.5
    k3p: 1.0
reference:
  shape: circle
  radius: 0.08
  period: 10.05
phases:
  - {name: steady, t0: 4.0, t1: 30.0}
