# The UR5e's and its Robotiq 2F-85's facts that neither ur5e.urdf nor ur5e.srdf carries
# (docs/robots/ur5e.md gives the sources and marks what is assumed).
#
# tool_frame: between the finger pads, 0.15 m beyond the flange (assumed); hand_link: the
# gripper's body, the palm a grasp keeps clear of the object.
tool_frame: gripper_tcp
hand_link: gripper_base
# The 2F-85 as a mimic prismatic pair: right_finger_joint mimics finger_joint; the opening
# is the sum of both fingers' travel, the published 0.085 m stroke.
gripper:
  joints: [finger_joint]
  open_width: 0.085
  closed_width: 0.0
# A parallel gripper: from the side, from above an upright object and from above one lying.
grasp_families: [side, top, lying]
# Upper arm up, forearm level, the tool pointing down 0.34 m above the base, fingers open.
ready:
  shoulder_pan_joint: 0.0
  shoulder_lift_joint: -1.570796327
  elbow_joint: 1.570796327
  wrist_1_joint: -1.570796327
  wrist_2_joint: -1.570796327
  wrist_3_joint: 0.0
  finger_joint: 0.0425
# Acceleration limits are not published (the ROS description says so); assumed: 5 rad/s^2
# per joint, 0.5 m/s^2 per finger; jerk: assumed 2500 rad/s^3 (the Panda's ratio of jerk to
# acceleration, 500 per second).
limits:
  shoulder_pan_joint: {max_acceleration: 5.0, max_jerk: 2500}
  shoulder_lift_joint: {max_acceleration: 5.0, max_jerk: 2500}
  elbow_joint: {max_acceleration: 5.0, max_jerk: 2500}
  wrist_1_joint: {max_acceleration: 5.0, max_jerk: 2500}
  wrist_2_joint: {max_acceleration: 5.0, max_jerk: 2500}
  wrist_3_joint: {max_acceleration: 5.0, max_jerk: 2500}
  finger_joint: {max_acceleration: 0.5}
