# The demo pick-and-place cell (format: common/config/README.md) with the real UR5: its URDF and
# collision meshes, checked by the pinned covering spheres and the convex parts of the link meshes
# (collision_check: spheres, the default; `exact` would confirm a touch on the meshes). All in the
# robot base frame (the UR controller's base frame): UR5 base at the origin, z up, metres and radians.
# tests/data/cells/demo_capsules.yaml is this cell with the capsule preset UR5 (test-only).
name: demo
robot:
  # The real UR5: its URDF and collision meshes from ros-industrial/universal_robot
  # (deploy/robots/README.md). The chain runs from base_link to tool0; the controller's base frame
  # is the URDF's link "base" (pi about z from base_link), in which base_pose and joint values are.
  urdf: ../robots/ur5.urdf
  base_link: base_link
  tip_link: tool0
  package_paths: {ur_description: ../robots/ur_description}
  # Self-collision pairs to skip, computed on the exact meshes (cellplan-robot-pairs; see the file):
  # a pair list judged on the spheres would skip pairs the meshes can collide in.
  self_collision: ../robots/ur5_self_collision.yaml
  # Covering spheres of the link meshes, fitted once (cellplan-fit-spheres; see the file).
  spheres: ../robots/ur5_spheres.yaml
  collision_check: spheres
  base_pose: {xyz: [0, 0, 0], rpy: [0, 0, 0]}
  tcp_offset_z: 0.15          # = gripper length G_h: the TCP is between the fingertips
  # joint_limits, v_max: the URDF's (+-2pi, elbow +-pi; 180 deg/s); a_max: the default pi rad/s^2.

gripper:
  length: 0.15                # G_h, flange to TCP
  open_width: 0.08            # G_w when empty-handed
  closed_width: 0.03          # G_w when holding: the workpiece's 0.03 m width
  release_width: 0.05         # lets go opening only this far: the fingers clear placed neighbours
  # body / finger unset: sized from the length (palm 0.06 x 0.11 x 0.09, fingers 0.0225 x 0.01 x
  # 0.06, fingertips at the TCP, closing along the tool y axis).

obstacles:
  - name: table               # 1.6 x 1.2 slab, top face at z = 0
    box: [1.6, 1.2, 0.05]
    pose: {xyz: [0.2, 0.0, -0.025]}
  - name: tray                # top at z = 0.03; x 0.14..0.62, y -0.505..-0.095: 40 pieces with
    box: [0.48, 0.41, 0.03]   # room for the fingers at release_width (gen-task), all reachable
    pose: {xyz: [0.38, -0.30, 0.015]}
  - name: fixture             # top at z = 0.05; 5 x 8 slots, x 0.22..0.46, y 0.19875..0.60125 (solid)
    box: [0.30, 0.45, 0.05]
    pose: {xyz: [0.34, 0.40, 0.025]}  # off the post: a slot right behind it was unplannable
  - name: post                # stands across the straight swing from tray to fixture
    box: [0.06, 0.06, 0.35]
    pose: {xyz: [0.45, 0.02, 0.175]}
  - name: camera_mast
    box: [0.05, 0.05, 1.0]
    pose: {xyz: [-0.35, -0.45, 0.5]}

workpiece_types:
  - name: box                 # 0.05 long (tool x), 0.03 wide (gripped across, tool y), 0.02 high
    box: [0.05, 0.03, 0.02]
    # grasp_offset unset: the workpiece centre is the TCP.

# Why these pairs may touch:
# - base_link_inertia / table: the robot is bolted onto the table top (z = 0).
# - held / tray, only during grasp_retreat: the piece leaves the tray (bottom z = 0.03 = tray top).
# - held / fixture, only during put_approach: it lands in its slot (bottom z = 0.05 = fixture top).
# A phase-limited pair applies only within contact_zone (default 5 mm) of the rest pose of those
# linear moves: a transfer (carry move) may not drag the piece over the tray or through the
# fixture (services/path/lib/query_world.h; with a linear move off, the transfer's end at the rest
# pose takes its place).
# The fingers need no pair: their tips end at the TCP, 0.01 m above the tray at the grasp
# (TCP z = 0.04) and above the fixture at the put-down (TCP z = 0.06), i.e. clear of the 0.005 m
# margin. The other workpieces are obstacles: those on the tray (except the one being grasped,
# from its grasp_approach on) and those already put down. gen-task spaces the pieces on the tray
# so that the fingers at release_width keep 6 mm from every neighbour. Slot pitches leave 10 mm between placed pieces along x and, across, room
# for the fingers at release_width (10 mm to the released piece, 7.5 mm to the neighbour).
allowed_collisions:
  - [base_link_inertia, table]
  - {pair: [held, tray], during: [grasp_retreat]}
  - {pair: [held, fixture], during: [put_approach]}

safety_margin: 0.005
