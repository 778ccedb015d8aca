# The authors' PID run on the real Sawyer (sento86/sawyer_ws, comp_data/PID/real/real_PID.bag,
# 30 s, recorded 2018-08-10 like real_SMC.bag; superseded/SMC_PID/PID_real.bag, 15 s), as
# near as this project's PI baseline comes to it.
#
# What is known and what is not:
#   * The script that ran it is not in their repository (no force PID at any commit: the
#     only PID there is ROS control_toolbox's class in sawyer_sim_examples/pid.py, used by
#     a Cartesian teleoperation example and the Gazebo joint controllers' gains). Their
#     gains are therefore NOT known; the PI baseline's design rule stands in for them (a
#     critically damped double pole at 1/Kc on the nominal contact: the same bandwidth
#     budget as the SMC's Level 1), on the SMC script's Kc (0.15 on z, 0.195 on torques).
#   * The recording says what the run did: the in-plane force holds still (Fy 1.34-1.95 N,
#     -0.3 net turns in 26 s against +8 under the SMC), so the tool did not circle: a press
#     at a fixed point; and the tilting torques stay at 0.21 and -0.22 N·m throughout, so the
#     orientation was held, not force-controlled. Here: reference shape point; the PI acts
#     on z, alpha and beta (the baseline's three rows; on the flat plate the torques stay
#     near zero, where theirs stayed at their first value).
#   * Fz,ref = -15 N, Ts = 20 ms, the same approach, Levels 2 and 3 as authors_smc.yaml
#     (underdamped by Section 6's own rule: loading warns so, and the file keeps them).
# Fz standard deviation in the recording: 0.10 N (80 % of its variance above 10 Hz, a line
# at 49.9 Hz: the force loop itself is calmer still); 0.21 N in PID_real.bag.
kind: polishing
name: authors_pid
description: >-
  The authors' real-robot PID run as the PI baseline (their gains are not published: the
  design rule on their Kc 0.15 / 0.195), a press at a fixed point, Ts 20 ms, 30 s.
seed: 1
duration: 30
controller:
  period: 0.02
  force_law: pi
  level1:
    kc: [0.15, 0.195, 0.195]
    fz_ref: -15.0
    approach_speed: 0.005
  level2:
    k_tv: 3.0
    k_tp: 5.0
    tracked_axes: [x, y, gamma]
  level3:
    k3v: 0.5
    k3p: 1.0
reference:
  shape: point
phases:
  - {name: steady, t0: 4.0, t1: 30.0}
