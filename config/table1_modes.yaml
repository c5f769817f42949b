# Overlay: take omega_mn and g_mn verbatim from Table 1 of the paper instead of computing
# them from the disc (the paper's own simulations did this).  Layer it after a case file:
#   squeal simulate --params-file config/fig8b.yaml --params-file config/table1_modes.yaml
/**:
  ros__parameters:
    modes:
      source: table
      m: [0, 1, 2, 3, 4]
      n: [1, 1, 1, 1, 1]
      frequency_hz: [3020.0, 2922.0, 3655.0, 6482.0, 10980.0]
      g_real: [0.0, 0.0, 0.0, 0.0, 0.0]
      g_imag: [1.969e-6, 4.124e-6, 3.472e-6, 2.141e-6, 1.409e-6]   # Table 1 (its 1e-9 column), paper scale
