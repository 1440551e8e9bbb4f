<?xml version="1.0"?>
<!--
  Universal Robots UR5e with a Robotiq 2F-85 gripper, written for mrtmp from published
  facts; docs/robots/ur5e.md gives every number's source and marks the assumed ones.
  Kinematics: Universal Robots' e-Series DH parameters, in the frames of the Universal
  Robots ROS 2 description (default_kinematics.yaml: base_link turned by pi about z
  against the DH base; flange and tool0 at the end of wrist 3). Limits: its
  joint_limits.yaml (every joint +/-2 pi, the elbow +/-pi, pi rad/s). Collision geometry:
  capsules (a cylinder and two spheres each) of the link radii its physical_parameters.yaml
  gives, along the links' axes with its shoulder and elbow offsets; their lengths and the
  base's size are assumed from the DH offsets. The 2F-85 is a linkage; it is modelled, as
  many descriptions do, as two fingers on a mimic prismatic pair with the published
  0.085 m stroke; its coupling, body and finger pads are boxes and a cylinder of assumed
  size, the tool centre point 0.15 m beyond the flange (assumed). Inertias are rough; the
  simulator moves the arm kinematically.
-->
<robot name="ur5e">
  <link name="base_link">
    <inertial><origin xyz="0 0 0"/><mass value="4.0"/><inertia ixx="0.016" ixy="0" ixz="0" iyy="0.016" iyz="0" izz="0.016"/></inertial>
    <collision name="base"><origin xyz="0 0 0.043"/><geometry><cylinder radius="0.075" length="0.086"/></geometry></collision>
  </link>
  <joint name="shoulder_pan_joint" type="revolute">
    <parent link="base_link"/><child link="shoulder_link"/>
    <origin xyz="0 0 0.1625" rpy="0 0 3.141592654"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.283185307" upper="6.283185307" velocity="3.141592654" effort="150"/>
  </joint>
  <link name="shoulder_link">
    <inertial><origin xyz="0 0 0"/><mass value="3.761"/><inertia ixx="0.01504" ixy="0" ixz="0" iyy="0.01504" iyz="0" izz="0.01504"/></inertial>
    <collision name="column_body"><origin xyz="0 0 -0.035" rpy="0 0 0"/><geometry><cylinder radius="0.06" length="0.07"/></geometry></collision>
    <collision name="column_end"><origin xyz="0 0 -0.07"/><geometry><sphere radius="0.06"/></geometry></collision>
    <collision name="column_end"><origin xyz="0 0 0"/><geometry><sphere radius="0.06"/></geometry></collision>
    <collision name="housing_body"><origin xyz="0 -0.03 0" rpy="1.5708 0 0"/><geometry><cylinder radius="0.06" length="0.12"/></geometry></collision>
    <collision name="housing_end"><origin xyz="0 0.03 0"/><geometry><sphere radius="0.06"/></geometry></collision>
    <collision name="housing_end"><origin xyz="0 -0.09 0"/><geometry><sphere radius="0.06"/></geometry></collision>
  </link>
  <joint name="shoulder_lift_joint" type="revolute">
    <parent link="shoulder_link"/><child link="upper_arm_link"/>
    <origin xyz="0 0 0" rpy="1.570796327 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.283185307" upper="6.283185307" velocity="3.141592654" effort="150"/>
  </joint>
  <link name="upper_arm_link">
    <inertial><origin xyz="0 0 0"/><mass value="8.058"/><inertia ixx="0.03223" ixy="0" ixz="0" iyy="0.03223" iyz="0" izz="0.03223"/></inertial>
    <collision name="tube_body"><origin xyz="-0.2125 0 0.138" rpy="0 1.5708 0"/><geometry><cylinder radius="0.054" length="0.425"/></geometry></collision>
    <collision name="tube_end"><origin xyz="0 0 0.138"/><geometry><sphere radius="0.054"/></geometry></collision>
    <collision name="tube_end"><origin xyz="-0.425 0 0.138"/><geometry><sphere radius="0.054"/></geometry></collision>
    <collision name="elbow_body"><origin xyz="-0.425 0 0.084" rpy="0 0 0"/><geometry><cylinder radius="0.06" length="0.108"/></geometry></collision>
    <collision name="elbow_end"><origin xyz="-0.425 0 0.138"/><geometry><sphere radius="0.06"/></geometry></collision>
    <collision name="elbow_end"><origin xyz="-0.425 0 0.03"/><geometry><sphere radius="0.06"/></geometry></collision>
  </link>
  <joint name="elbow_joint" type="revolute">
    <parent link="upper_arm_link"/><child link="forearm_link"/>
    <origin xyz="-0.425 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.141592654" upper="3.141592654" velocity="3.141592654" effort="150"/>
  </joint>
  <link name="forearm_link">
    <inertial><origin xyz="0 0 0"/><mass value="2.846"/><inertia ixx="0.01138" ixy="0" ixz="0" iyy="0.01138" iyz="0" izz="0.01138"/></inertial>
    <collision name="tube_body"><origin xyz="-0.2211 0 0.007" rpy="0 1.5708 0"/><geometry><cylinder radius="0.04" length="0.3422"/></geometry></collision>
    <collision name="tube_end"><origin xyz="-0.05 0 0.007"/><geometry><sphere radius="0.04"/></geometry></collision>
    <collision name="tube_end"><origin xyz="-0.3922 0 0.007"/><geometry><sphere radius="0.04"/></geometry></collision>
    <collision name="wrist_body"><origin xyz="-0.3922 0 0.07015" rpy="0 0 0"/><geometry><cylinder radius="0.045" length="0.1263"/></geometry></collision>
    <collision name="wrist_end"><origin xyz="-0.3922 0 0.007"/><geometry><sphere radius="0.045"/></geometry></collision>
    <collision name="wrist_end"><origin xyz="-0.3922 0 0.1333"/><geometry><sphere radius="0.045"/></geometry></collision>
  </link>
  <joint name="wrist_1_joint" type="revolute">
    <parent link="forearm_link"/><child link="wrist_1_link"/>
    <origin xyz="-0.3922 0 0.1333" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.283185307" upper="6.283185307" velocity="3.141592654" effort="28"/>
  </joint>
  <link name="wrist_1_link">
    <inertial><origin xyz="0 0 0"/><mass value="1.37"/><inertia ixx="0.00548" ixy="0" ixz="0" iyy="0.00548" iyz="0" izz="0.00548"/></inertial>
    <collision name="housing_body"><origin xyz="0 -0.04985 0" rpy="1.5708 0 0"/><geometry><cylinder radius="0.045" length="0.0997"/></geometry></collision>
    <collision name="housing_end"><origin xyz="0 0 0"/><geometry><sphere radius="0.045"/></geometry></collision>
    <collision name="housing_end"><origin xyz="0 -0.0997 0"/><geometry><sphere radius="0.045"/></geometry></collision>
  </link>
  <joint name="wrist_2_joint" type="revolute">
    <parent link="wrist_1_link"/><child link="wrist_2_link"/>
    <origin xyz="0 -0.0997 0" rpy="1.570796327 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.283185307" upper="6.283185307" velocity="3.141592654" effort="28"/>
  </joint>
  <link name="wrist_2_link">
    <inertial><origin xyz="0 0 0"/><mass value="1.3"/><inertia ixx="0.0052" ixy="0" ixz="0" iyy="0.0052" iyz="0" izz="0.0052"/></inertial>
    <collision name="housing_body"><origin xyz="0 0.0498 0" rpy="1.5708 0 0"/><geometry><cylinder radius="0.045" length="0.0996"/></geometry></collision>
    <collision name="housing_end"><origin xyz="0 0 0"/><geometry><sphere radius="0.045"/></geometry></collision>
    <collision name="housing_end"><origin xyz="0 0.0996 0"/><geometry><sphere radius="0.045"/></geometry></collision>
  </link>
  <joint name="wrist_3_joint" type="revolute">
    <parent link="wrist_2_link"/><child link="wrist_3_link"/>
    <origin xyz="0 0.0996 0" rpy="1.570796327 3.141592654 3.141592654"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.283185307" upper="6.283185307" velocity="3.141592654" effort="28"/>
  </joint>
  <link name="wrist_3_link">
    <inertial><origin xyz="0 0 0"/><mass value="0.365"/><inertia ixx="0.00146" ixy="0" ixz="0" iyy="0.00146" iyz="0" izz="0.00146"/></inertial>
    <collision name="flange_disk"><origin xyz="0 0 -0.0125"/><geometry><cylinder radius="0.04" length="0.025"/></geometry></collision>
  </link>
  <joint name="wrist_3_flange" type="fixed">
    <parent link="wrist_3_link"/><child link="flange"/>
    <origin xyz="0 0 0" rpy="0 -1.570796327 -1.570796327"/>
  </joint>
  <link name="flange">
  </link>
  <joint name="flange_tool0" type="fixed">
    <parent link="flange"/><child link="tool0"/>
    <origin xyz="0 0 0" rpy="1.570796327 0 1.570796327"/>
  </joint>
  <link name="tool0">
  </link>
  <joint name="gripper_mount" type="fixed">
    <parent link="tool0"/><child link="gripper_base"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
  </joint>
  <link name="gripper_base">
    <inertial><origin xyz="0 0 0"/><mass value="0.925"/><inertia ixx="0.0037" ixy="0" ixz="0" iyy="0.0037" iyz="0" izz="0.0037"/></inertial>
    <collision name="body"><origin xyz="0 0 0.0425"/><geometry><cylinder radius="0.04" length="0.085"/></geometry></collision>
    <collision name="linkage"><origin xyz="0 0 0.1075"/><geometry><box size="0.05 0.095 0.035"/></geometry></collision>
  </link>
  <joint name="finger_joint" type="prismatic">
    <parent link="gripper_base"/><child link="left_finger"/>
    <origin xyz="0 0 0.13" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="0" upper="0.0425" velocity="0.075" effort="235"/>
  </joint>
  <link name="left_finger">
    <inertial><origin xyz="0 0 0"/><mass value="0.05"/><inertia ixx="0.0002" ixy="0" ixz="0" iyy="0.0002" iyz="0" izz="0.0002"/></inertial>
    <collision name="pad"><origin xyz="0 0.005 0.02"/><geometry><box size="0.022 0.01 0.04"/></geometry></collision>
  </link>
  <joint name="right_finger_joint" type="prismatic">
    <parent link="gripper_base"/><child link="right_finger"/>
    <origin xyz="0 0 0.13" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="0" upper="0.0425" velocity="0.075" effort="235"/>
    <mimic joint="finger_joint" multiplier="1" offset="0"/>
  </joint>
  <link name="right_finger">
    <inertial><origin xyz="0 0 0"/><mass value="0.05"/><inertia ixx="0.0002" ixy="0" ixz="0" iyy="0.0002" iyz="0" izz="0.0002"/></inertial>
    <collision name="pad"><origin xyz="0 -0.005 0.02"/><geometry><box size="0.022 0.01 0.04"/></geometry></collision>
  </link>
  <joint name="gripper_tcp_joint" type="fixed">
    <parent link="gripper_base"/><child link="gripper_tcp"/>
    <origin xyz="0 0 0.15" rpy="0 0 0"/>
  </joint>
  <link name="gripper_tcp">
  </link>
</robot>
