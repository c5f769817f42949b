# Heckl & Abrahams (2000), Figure 7(c): linear friction law (eq 5.1), loss factors of
# Table 2 column (c).  Section 5.3: (2,1) and (3,1) unstable, (3,1) dominating; the amplitude grows without bound.
/**:
  ros__parameters:
    friction:
      law: linear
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
      loss_factor: [0.07, 0.07, 0.02, 0.002, 0.07]   # Table 2, Figures 7(c), 8(c)
    contact:
      radius: 0.0          # 0 = rim, r' = a
      angle: 0.0
