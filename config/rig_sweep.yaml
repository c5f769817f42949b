# The paper's model rig (Fig. 2): the disc rolls on a turn-table at radius r_t, the
# table turns at Omega, and the disc plane is misaligned by alpha from the tangent of
# its path, so V = Omega r_t sin(alpha).  Here alpha ramps up and back down:
#   squeal simulate --route config/rig_sweep.yaml --duration 2.2 --json
#
# The paper gives no rig dimensions or speeds; r_t = 0.2 m and Omega = 1 rad/s are
# example inputs (U = 0.2 m/s).  alpha up to 3e-4 rad gives V up to 60 um/s, around
# the paper's V = 50 um/s.  With the default (continuous) stick/slip law the rest
# state lies in the stick band while V < F0/|Gamma| = 1.069 N / 1e5 N s/m = 10.7 um/s,
# i.e. alpha < 5.35e-5 rad: the disc squeals above that angle and falls quiet below it
# (predicted crossings t = 0.178 s and 1.822 s; measured, docs/operation.md, Routes: above 60 dB
# re 1e-9 m/s from 0.20 s to 1.81 s, up to 92.8 dB at alpha = 3e-4 rad).
route:
  parameters:
    operation.mode: rig
    operation.rig_radius: 0.2          # m, r_t
    operation.rig_angular_speed: 1.0   # rad/s, Omega
  misalignment:                        # [time s, alpha rad], linear in between
    - [0.0, 0.0]
    - [1.0, 3.0e-4]
    - [2.0, 0.0]
