# A tight curve for the paper's lab disc (default disc, modes and stick/slip law):
#   squeal simulate --route config/route_tight_curve.yaml --duration 1.2 --json
#   squeal route --ros-args -p route_file:=config/route_tight_curve.yaml   (with a wheel)
#
# The default disc is the paper's model wheel (a = 38 mm) with its friction law, which
# holds for crabbing speeds of tens of um/s (Section 5.2: V = 50 um/s).  So this route
# is at the scale of that rig: a 25 mm "bogie" rolling at 1 mm/s into a 0.5 m curve,
# which gives V = 1 mm/s * sin(atan(0.025/0.5)) = 49.9 um/s in the curve.  These are
# example inputs chosen for that V, not vehicle or track data.
#
# Measured (docs/operation.md, Routes): at rest on the straight (V = 0); squeal of mode (3,1) at
# 6460 Hz, 90.8 dB re 1e-9 m/s, from t = 0.23 s in the entry transition (the rest state
# turns unstable once V > F0/|Gamma| = 10.7 um/s, here at t = 0.221 s) to t = 0.78 s
# in the exit transition (V falls below 10.7 um/s at t = 0.779 s); quiet after.
route:
  parameters:
    operation.mode: curve
    operation.wheelbase: 0.025      # m, L
    operation.bogie: rigid
    operation.position: trailing_radial
    operation.axle: leading
  segments:
    - {type: straight, length: 0.2e-3}                 # m
    - {type: transition, length: 0.1e-3, radius: 0.5}  # clothoid into R = 0.5 m
    - {type: curve, length: 0.4e-3, radius: 0.5}
    - {type: exit, length: 0.1e-3}                     # clothoid back to straight
    - {type: straight, length: 0.4e-3}
  speed:                                               # [distance m, speed m/s]
    - [0.0, 1.0e-3]
