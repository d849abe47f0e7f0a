# TEST-ONLY: the demo cell's tray, fixture and post with the real UR10 (issue 12: a second robot
# from the same source, so that nothing is UR5-specific; tests/e2e/ur10_e2e_test.cc). The UR10
# stands 0.30 m further back than the demo's UR5 (robot.base_pose), so the same gen-task tasks
# (poses in the cell frame) put the far tray pieces up to 1.05 m from its base axis: beyond the
# UR5's reach (it has no IK solution past ~0.85 m) and inside the UR10's (1.3 m). Obstacles,
# gripper and workpieces as deploy/demo/cell.yaml.
# Cell frame: the demo's (the tray and fixture where gen-task puts them), z up, metres, radians.
name: ur10_demo
robot:
  # The real UR10 from ros-industrial/universal_robot (deploy/robots/README.md), as the demo cell's
  # UR5: base_pose and joint values in the controller's base frame (the URDF's link "base").
  urdf: ../../../deploy/robots/ur10.urdf
  base_link: base_link
  tip_link: tool0
  package_paths: {ur_description: ../../../deploy/robots/ur_description}
  # Computed on the exact meshes by cellplan-robot-pairs (the file says how).
  self_collision: ../../../deploy/robots/ur10_self_collision.yaml
  spheres: ../../../deploy/robots/ur10_spheres.yaml
  collision_check: spheres
  base_pose: {xyz: [-0.30, 0, 0], rpy: [0, 0, 0]}
  tcp_offset_z: 0.15
  # joint_limits, v_max: the UR10 URDF's (+-2pi, elbow +-pi; base and shoulder 120 deg/s, the
  # others 180 deg/s); a_max: the default pi rad/s^2.

gripper:
  length: 0.15
  open_width: 0.08
  closed_width: 0.03
  release_width: 0.05

obstacles:
  - name: table               # 1.6 x 1.2 slab, top face at z = 0; the UR10 at x = -0.30 on it
    box: [1.6, 1.2, 0.05]
    pose: {xyz: [0.2, 0.0, -0.025]}
  - name: tray                # as the demo's: x 0.14..0.62, y -0.505..-0.095 (0.44-1.05 m from the UR10)
    box: [0.48, 0.41, 0.03]
    pose: {xyz: [0.38, -0.30, 0.015]}
  - name: fixture             # as the demo's: 5 x 8 slots, x 0.22..0.46, y 0.19875..0.60125
    box: [0.30, 0.45, 0.05]
    pose: {xyz: [0.34, 0.40, 0.025]}
  - name: post                # across the swing from tray to fixture, 0.75 m from the UR10's axis
    box: [0.06, 0.06, 0.35]
    pose: {xyz: [0.45, 0.02, 0.175]}
  - name: camera_mast         # behind the robot as in the demo, beside the table
    box: [0.05, 0.05, 1.0]
    pose: {xyz: [-0.75, -0.70, 0.5]}

workpiece_types:
  - name: box
    box: [0.05, 0.03, 0.02]

# As in the demo cell (deploy/demo/cell.yaml says why each pair may touch).
allowed_collisions:
  - [base_link_inertia, table]
  - {pair: [held, tray], during: [grasp_retreat]}
  - {pair: [held, fixture], during: [put_approach]}

safety_margin: 0.005
