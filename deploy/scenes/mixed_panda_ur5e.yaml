# A Panda and a UR5e with a Robotiq 2F-85 facing each other across the paper's table, six
# objects, two targets: a mixed team (each robot's files in deploy/robots).
mrtmp_scene: 1
name: mixed_panda_ur5e
table:
  pose: {position: [0, 0, 0.75], yaw: 0}   # centre of the top surface
  size: [0.9, 1.0]                          # m along the table's x and y
  thickness: 0.05
robots:
  - id: r1
    description: mrtmp://robots/panda.urdf
    base: {position: [-0.55, 0, 0.75], yaw: 0}
    # actuated joints in URDF order: 7 arm joints (rad), then the finger (m)
    initial_joints: [0, -0.785398, 0, -2.356194, 0, 1.570796, 0.785398, 0.04]
  - id: r2
    description: mrtmp://robots/ur5e.urdf
    base: {position: [0.55, 0, 0.75], yaw: 3.141593}
    # 6 arm joints (rad), then the gripper's finger (m): ur5e.yaml's ready pose
    initial_joints: [0, -1.570796, 1.570796, -1.570796, -1.570796, 0, 0.0425]
safe_regions:
  - id: safe_r1
    pose: {position: [-0.65, -0.51, 0.75], yaw: 0}
    size: [0.36, 0.48]
  - id: safe_r2
    pose: {position: [0.65, 0.51, 0.75], yaw: 0}
    size: [0.36, 0.48]
targets: [t1, t2]
objects:   # pose: the centre of the object; yaw, rpy: [r, p, y] or quaternion_xyzw: [x, y, z, w]
  - {id: t1, shape: cylinder, radius: 0.03, height: 0.12, mass: 0.2, pose: {position: [-0.05, 0.10, 0.81], yaw: 0}}
  - {id: t2, shape: cylinder, radius: 0.03, height: 0.12, mass: 0.2, pose: {position: [0.08, -0.15, 0.81], yaw: 0}}
  - {id: o1, shape: cylinder, radius: 0.03, height: 0.12, mass: 0.2, pose: {position: [-0.16, 0.08, 0.81], yaw: 0}}
  - {id: o2, shape: box, size: [0.055, 0.055, 0.12], mass: 0.2, pose: {position: [-0.14, 0.19, 0.81], yaw: 0.4}}
  - {id: o3, shape: cylinder, radius: 0.03, height: 0.12, mass: 0.2, pose: {position: [0.18, -0.12, 0.81], yaw: 0}}
  - {id: o4, shape: box, size: [0.055, 0.055, 0.12], mass: 0.2, pose: {position: [0.16, -0.24, 0.81], yaw: -0.3}}
