# Default configuration of squeal_ros (= fig8b.yaml plus node settings).
# Heckl & Abrahams (2000), Figure 8(b): stick/slip friction law (eq 5.2, continuous
# reading), loss factors of Table 2 column (b).  Limit cycle at mode (3,1) ~6.46 kHz, peak velocity ~ V.
/**:
  ros__parameters:
    friction:
      law: stick_slip
      f0: 1.06929          # F0 = M_d g = 0.109 kg * 9.81 m/s^2 [N]
      gamma: 15000.0       # slip slope [N s/m]
      stick_slope: -100000.0   # Gamma [N s/m] (stick_slip only)
      delta_v: 0.0         # 0 = from continuity (F0 + gamma V)/(gamma - Gamma)
    crabbing_speed: 5.0e-5 # V [m/s]
    time_step: 6.0e-6      # Delta t [s]
    disc:                  # Section 5.1, steel
      outer_radius: 0.038
      inner_radius: 0.010
      thickness: 0.003
      youngs_modulus: 2.0e+11
      density: 8000.0
      poisson_ratio: 0.3
    modes:
      source: disc         # computed from the disc (Appendix A); see table1_modes.yaml
      normalisation: paper # Table 1's scale of g_mn (see docs/model.md)
      m: [0, 1, 2, 3, 4]
      n: [1, 1, 1, 1, 1]
      loss_factor: [0.07, 0.07, 0.07, 0.004, 0.02]   # Table 2, Figures 7(b), 8(b)
    contact:
      radius: 0.0          # 0 = rim, r' = a
      angle: 0.0
    # --- wheel node ---
    real_time_factor: 1.0  # 1 = real time, 0 = as fast as possible
    block_duration: 0.01   # s of simulated time per published block
    lockstep: false
    lockstep_timeout: 1.0  # s
    control_watchdog: 0.5  # s; 0 = off
    max_control_force: 1000.0  # N
    publish_clock: true
    diagnostics_period: 1.0    # s
