# A target under a low shelf (a fixture 2 cm above its top): every straight lift hits the
# shelf, the way back out from under it and then up is found by planning the lift.
mrtmp_scene: 1
name: shelf_over_target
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
  - {id: safe_r2, pose: {position: [0.65, 0.51, 0.75], yaw: 3.141593}, size: [0.36, 0.48]}
  - {id: safe_r2_left, pose: {position: [0.65, -0.51, 0.75], yaw: 3.141593}, size: [0.36, 0.48]}
targets: [t1]
objects:
  - {id: t1, shape: cylinder, radius: 0.03, height: 0.12, mass: 0.2, pose: {position: [-0.150, 0.000, 0.81], yaw: 0}}
fixtures:
  - {id: slab, shape: box, size: [0.14, 0.30, 0.01], pose: {position: [-0.12, 0.0, 0.895], yaw: 0}}
