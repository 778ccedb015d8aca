# The disturbance map (robustness maps, question 1): where each switching-gain law keeps
# the contact while the hand holding the corner drifts. hand_held: 14 s on the table (the
# calm phase in which an adaptive gain settles), then the corner held 0.1 m up with the
# hand's seeded drift (band 0-0.5 Hz, 98.9 % of a held hand's motion lies below 2 Hz)
# scaled like a sinusoid of the amplitude swept. Amplitudes from none to 40 mm: no figure
# was found for holding a sheet at arm's length for tens of seconds (an assumption); 40 mm
# is half the drift reached without vision over a minute of repeated motion (5-8 cm).
# M1 and M4 have no robot parameters in the paper; theirs follow stated rules, not a
# tuning. M1 adapts each weight, with K_int so that a persistent |phi_z| of 1 N doubles
# W_z (0.01) in 10 s. M4's psi is in the units of phi, and one psi cannot suit phi_z (N)
# and phi_alpha (N m) per weight (the torque rows then lose their gain and the tool tips
# over), so M4 adapts the scalar u+ (eq. 16 as written): K_int so that |phi| = 1 N doubles
# u+ (0.84) in 10 s, psi = 0.5 N (phi_z's chattering band on the table), and eta so that
# eta*(e^|phi| - 1) reaches u+ = 0.84 only when |phi| = |Fz,ref| = 15 N (the contact lost):
# eta = 0.84/(e^15 - 1) = 2.6e-7. (phi is in newtons here, in Section 5's motor in rad/s;
# with eta = K_int the 4 N of phi just after engagement gave u+ = 5 and the gain ran away
# to 1e15 within 0.2 s in every run.) It starts from u+ = 0, as eq. (16) does.
kind: sweep
name: hand_disturbance
description: >-
  FSG, M1, M4, M5 (relaxed to 2 samples) and M5 with a floor, on the corner held by a
  drifting hand: 0 to 40 mm, three seeds (the drift's and the sensor noise's).
base: hand_held
axes:
  law:
    FSG: {controller: {switching_gain: {law: FSG}}}
    M1: {controller: {switching_gain: {law: M1, adapt: weights, k_int: 0.001}}}
    M4: {controller: {switching_gain: {law: M4, adapt: gain, k_int: 0.084, psi: 0.5, eta: 2.6e-7}}}
    M5: {controller: {switching_gain: {law: M5, adapt: weights, mu: 0.02, relax_samples: 2}}}
    M5 floor: {controller: {switching_gain: {law: M5, adapt: weights, mu: 0.02, relax_samples: 2, lower_bound: 0.005}}}
  drift_m: {path: station.plate_support.hand.drift_amplitude, values: [0.0, 0.01, 0.02, 0.03, 0.04]}
  seed: {path: seed, values: [1, 2, 3]}
map: {kind: disturbance, axis: drift_m, phase: held}
