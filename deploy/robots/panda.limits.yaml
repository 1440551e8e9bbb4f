# Acceleration and jerk limits of the Panda's joints, which URDF cannot carry (it has
# position, velocity and effort). Franka's published values (frankaemika/docs, Panda;
# shared/robots/panda-facts.md); MoveIt's panda config uses 25 % of the accelerations.
# Read beside panda.urdf: a robot description X.urdf has its limits in X.limits.yaml.
joints:
  panda_joint1: {max_acceleration: 15.0, max_jerk: 7500}
  panda_joint2: {max_acceleration: 7.5, max_jerk: 3750}
  panda_joint3: {max_acceleration: 10.0, max_jerk: 5000}
  panda_joint4: {max_acceleration: 12.5, max_jerk: 6250}
  panda_joint5: {max_acceleration: 15.0, max_jerk: 7500}
  panda_joint6: {max_acceleration: 20.0, max_jerk: 10000}
  panda_joint7: {max_acceleration: 20.0, max_jerk: 10000}
  panda_finger_joint1: {max_acceleration: 1.0}
