# Section 5, Fig. 3: constant motor parameters, ω_ref a sinusoid for 0-6 s then constant.
kind: dc_motor
name: dc_motor_sinusoid
description: >-
  Fig. 3 of the paper: FSG and M1-M5 with ω_ref = 0.5 + 0.5·sin(1.33·π·t) rad/s for 0-6 s,
  then 0.5 rad/s until 10 s; J_m = 0.1 kg·m² throughout.
duration: 10.0
motor:            # Section 5.1
  j_m: 0.1        # kg·m² (constant: no inertia schedule)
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
omega_ref:        # ω_ref(t), rad/s; sinusoid = offset + amplitude·sin(2π·frequency·t + phase)
  - {kind: sinusoid, t0: 0.0, t1: 6.0, offset: 0.5, amplitude: 0.5, frequency: 0.665}  # 1.33π rad/s
  - {kind: constant, t0: 6.0, t1: 10.0, value: 0.5}
windows:          # the steady windows of the metrics (s)
  - {t0: 1.5, t1: 6.0, label: "sinusoid"}
  - {t0: 7.0, t1: 10.0, label: "constant"}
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
  error_zoom: 0.01   # rad/s
  bottom: omega_ref
