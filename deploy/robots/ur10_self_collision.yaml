# Self-collision pairs to skip, computed by cellplan-robot-pairs from the URDF's collision
# geometry (adjacent links; pairs never / always in contact over the samples), judged on the exact meshes (broad phase: the spheres of deploy/robots/ur10_spheres.yaml).
# Regenerate: cellplan-robot-pairs --urdf deploy/robots/ur10.urdf --package ur_description=deploy/robots/ur_description --spheres deploy/robots/ur10_spheres.yaml --samples 10000 --seed 1 --margin 0.005 --out deploy/robots/ur10_self_collision.yaml
samples: 10000
seed: 1
margin: 0.005
disabled_pairs:
  - {a: base_link_inertia, b: shoulder_link, reason: adjacent}
  - {a: base_link_inertia, b: upper_arm_link, reason: never}
  - {a: base_link_inertia, b: wrist_1_link, reason: never}
  - {a: shoulder_link, b: upper_arm_link, reason: adjacent}
  - {a: shoulder_link, b: wrist_1_link, reason: never}
  - {a: upper_arm_link, b: forearm_link, reason: adjacent}
  - {a: forearm_link, b: wrist_1_link, reason: adjacent}
  - {a: wrist_1_link, b: wrist_2_link, reason: adjacent}
  - {a: wrist_1_link, b: wrist_3_link, reason: never}
  - {a: wrist_2_link, b: wrist_3_link, reason: adjacent}
