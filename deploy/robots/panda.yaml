# The Panda's facts that neither panda.urdf nor panda.srdf carries, read beside them (a
# robot X.urdf has X.srdf and X.yaml). Position and velocity limits stay in the URDF.
#
# tool_frame: the frame grasps are planned for (between the fingertips, Franka's TCP);
# hand_link: the palm the fingers hang from (grasps keep the object clear of it).
tool_frame: panda_hand_tcp
hand_link: panda_hand
# The two fingers: panda_finger_joint2 mimics panda_finger_joint1; the opening is the sum of
# both fingers' travel (0.04 m each).
gripper:
  joints: [panda_finger_joint1]
  open_width: 0.08
  closed_width: 0.0
# A parallel gripper: from the side (the paper's), from above an upright object, and from
# above one lying on its side.
grasp_families: [side, top, lying]
# The ready pose (MoveIt's "ready"), the fingers open: where a robot of a generated scene
# starts.
ready:
  panda_joint1: 0.0
  panda_joint2: -0.785398163
  panda_joint3: 0.0
  panda_joint4: -2.35619449
  panda_joint5: 0.0
  panda_joint6: 1.57079633
  panda_joint7: 0.785398163
  panda_finger_joint1: 0.04
# Acceleration and jerk limits, which URDF cannot carry: Franka's published values
# (frankaemika/docs, Panda; shared/robots/panda-facts.md); MoveIt's panda config uses
# 25 % of the accelerations.
limits:
  panda_joint1: {max_acceleration: 15.0, max_jerk: 7500}
  panda_joint2: {max_acceleration: 7.5, max_jerk: 3750}
  panda_joint3: {max_acceleration: 10.0, max_jerk: 5000}
  panda_joint4: {max_acceleration: 12.5, max_jerk: 6250}
  panda_joint5: {max_acceleration: 15.0, max_jerk: 7500}
  panda_joint6: {max_acceleration: 20.0, max_jerk: 10000}
  panda_joint7: {max_acceleration: 20.0, max_jerk: 10000}
  panda_finger_joint1: {max_acceleration: 1.0}
