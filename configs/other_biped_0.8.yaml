# Swing mode at 0.8 m/s for a biped of its own: configs/robots/other_biped.urdf, a
# 29 kg walker written by hand (docs/model.md, "A robot from its URDF"). The path is
# read from this file's folder. The keys left out keep their defaults
# (configs/swing_0.8.yaml writes every one out).
#   armswing-opt configs/other_biped_0.8.yaml      -> results/other_biped_0.8/

name: other_biped_0.8
mode: swing
speed: 0.8

model:
  urdf: robots/other_biped.urdf

limits:
  torque_max: 120.0          # N·m, the file's joint efforts
