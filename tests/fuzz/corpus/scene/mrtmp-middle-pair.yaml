# Two targets side by side in the middle of the table inside one ring of blockers: both arms work there, and each finds what the other removed gone.
mrtmp_scene: 1
name: middle_pair
table:
  pose: {position: [0, 0, 0.75], yaw: 0}
  size: [0.9, 1.0]
  thickness: 0.05
robots:
  - id: r1
    description: mrtmp://robots/panda.urdf
    base: {position: [-0.55, 0, 0.75], yaw: 0}
    initial_joints: [0, -0.785398, 0, -2.356194, 0, 1.570796, 0.785398, 0.04]
  - id: r2
    description: mrtmp://robots/panda.urdf
    base: {position: [0.55, 0, 0.75], yaw: 3.141593}
    initial_joints: [0, -0.785398, 0, -2.356194, 0, 1.570796, 0.785398, 0.04]
safe_regions:
  - {id: safe_r1, pose: {position: [-0.65, -0.51, 0.75], yaw: 0}, size: [0.36, 0.48]}
  - {id: safe_r1_left, pose: {position: [-0.65, 0.51, 0.75], yaw: 0}, size: [0.36, 0.48]}
  - {id: safe_r2, pose: {position: [0.65, 0.51, 0.75], yaw: 0}, size: [0.36, 0.48]}
  - {id: safe_r2_left, pose: {position: [0.65, -0.51, 0.75], yaw: 0}, size: [0.36, 0.48]}
targets: [t1, t2]
objects:
  - {id: t1, shape: cylinder, radius: 0.03, height: 0.12, mass: 0.2, pose: {position: [-0.045, 0.000, 0.81], yaw: 0}}
  - {id: t2, shape: cylinder, radius: 0.03, height: 0.12, mass: 0.2, pose: {position: [0.045, 0.000, 0.81], yaw: 0}}
  - {id: k0, shape: cylinder, radius: 0.03, height: 0.12, mass: 0.2, pose: {position: [0.130, 0.000, 0.81], yaw: 0}}
  - {id: k1, shape: cylinder, radius: 0.03, height: 0.12, mass: 0.2, pose: {position: [0.092, 0.092, 0.81], yaw: 0}}
  - {id: k2, shape: cylinder, radius: 0.03, height: 0.12, mass: 0.2, pose: {position: [0.000, 0.130, 0.81], yaw: 0}}
  - {id: k3, shape: cylinder, radius: 0.03, height: 0.12, mass: 0.2, pose: {position: [-0.092, 0.092, 0.81], yaw: 0}}
  - {id: k4, shape: cylinder, radius: 0.03, height: 0.12, mass: 0.2, pose: {position: [-0.130, 0.000, 0.81], yaw: 0}}
  - {id: k5, shape: cylinder, radius: 0.03, height: 0.12, mass: 0.2, pose: {position: [-0.092, -0.092, 0.81], yaw: 0}}
  - {id: k6, shape: cylinder, radius: 0.03, height: 0.12, mass: 0.2, pose: {position: [-0.000, -0.130, 0.81], yaw: 0}}
  - {id: k7, shape: cylinder, radius: 0.03, height: 0.12, mass: 0.2, pose: {position: [0.092, -0.092, 0.81], yaw: 0}}
