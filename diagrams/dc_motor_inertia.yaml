# Section 5, Fig. 2: constant ω_ref = 0.5 rad/s while the rotor's inertia J_m changes.
# Run: drake_polish.dc_motor_study.run_dc_motor_scenario(load_dc_motor_scenario(<this>), out)
kind: dc_motor
name: dc_motor_inertia
description: >-
  Fig. 2 of the paper: FSG and M1-M5 with J_m = 0.1 (0-2 s), ramping to 0.3 (2-3 s),
  0.3 (3-5 s), ramping to 0.033 (5-6 s), 0.033 (6-8 s) kg·m², at ω_ref = 0.5 rad/s.
duration: 8.0
motor:            # Section 5.1 (j_m is J_m(t0); the inertia schedule below drives it)
  j_m: 0.1        # kg·m²
  b_m: 0.1        # N·m·s
  k_e: 0.01       # V·s
  k_t: 0.01       # N·m/A
  r_m: 1.0        # Ω
  l_m: 0.5        # H
  omega0: 0.0     # rad/s
  current0: 0.0   # A
controller:
  period: 0.001   # Ts (s)
  kc: 0.1         # K_c,m (s)
inertia:          # J_m(t), kg·m²
  - {kind: constant, t0: 0.0, t1: 2.0, value: 0.1}
  - {kind: linear, t0: 2.0, t1: 3.0, value: 0.1, end_value: 0.3}
  - {kind: constant, t0: 3.0, t1: 5.0, value: 0.3}
  - {kind: linear, t0: 5.0, t1: 6.0, value: 0.3, end_value: 0.033}
  - {kind: constant, t0: 6.0, t1: 8.0, value: 0.033}
omega_ref:        # ω_ref(t), rad/s
  - {kind: constant, t0: 0.0, t1: 8.0, value: 0.5}
windows:          # the steady windows of the metrics (s)
  - {t0: 0.5, t1: 2.0, label: "J_m = 0.1"}
  - {t0: 3.0, t1: 5.0, label: "J_m = 0.3"}
  - {t0: 6.0, t1: 8.0, label: "J_m = 0.033"}
methods:          # name -> SwitchingGainConfig fields (u_plus in V; weights default [1.0])
  FSG: {law: FSG, u_plus: 100.0}
  M1: {law: M1, u_plus: 100.0, k_int: 500.0}
  M2: {law: M2, u_plus: 100.0, k_int: 500.0, psi: 0.01}
  M3: {law: M3, eta: 160.0, k_int: 1000.0, psi: 0.01}
  M4: {law: M4, eta: 160.0, k_int: 1000.0, psi: 0.01}
  M5: {law: M5, u_plus: 100.0, mu: 500.0}
simulator:        # one fixed RK3 step per tick (the motor is linear between ticks)
  integration_scheme: runge_kutta3
  max_step_size: 0.001
  use_error_control: false
plot:
  error_zoom: 0.01   # rad/s, half height of the zoomed error plot
  bottom: inertia
