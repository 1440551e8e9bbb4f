<?xml version="1.0"?>
<!--
  Franka Emika Panda with hand, written for mrtmp from the published facts in
  shared/robots/panda-facts.md: Franka's URDF joint origins and limits (frankaemika/docs),
  Franka's coarse collision capsules (each a cylinder and two spheres, radii without the
  safety inflation; planners add their own padding) and the finger dimensions.
  The closed-finger capsule of Franka's model is left out: the fingers are modelled as
  boxes at their real opening. Link and joint names follow MoveIt's panda model.
  Inertias are rough (solid-cylinder estimates); the simulator moves the arm kinematically.
-->
<robot name="panda">
  <link name="panda_link0">
    <inertial><origin xyz="0 0 0"/><mass value="2.9"/><inertia ixx="0.0116" ixy="0" ixz="0" iyy="0.0116" iyz="0" izz="0.0116"/></inertial>
    <collision name="capsule_body"><origin xyz="-0.075 0 0.06" rpy="0 1.570796 3.141593"/><geometry><cylinder radius="0.06" length="0.03"/></geometry></collision>
    <collision name="capsule_end"><origin xyz="-0.06 0 0.06"/><geometry><sphere radius="0.06"/></geometry></collision>
    <collision name="capsule_end"><origin xyz="-0.09 0 0.06"/><geometry><sphere radius="0.06"/></geometry></collision>
  </link>
  <link name="panda_link1">
    <inertial><origin xyz="0 0 0"/><mass value="2.74"/><inertia ixx="0.01096" ixy="0" ixz="0" iyy="0.01096" iyz="0" izz="0.01096"/></inertial>
    <collision name="capsule_body"><origin xyz="0 0 -0.1915" rpy="0 3.141593 0"/><geometry><cylinder radius="0.06" length="0.283"/></geometry></collision>
    <collision name="capsule_end"><origin xyz="0 0 -0.05"/><geometry><sphere radius="0.06"/></geometry></collision>
    <collision name="capsule_end"><origin xyz="0 0 -0.333"/><geometry><sphere radius="0.06"/></geometry></collision>
  </link>
  <link name="panda_link2">
    <inertial><origin xyz="0 0 0"/><mass value="2.74"/><inertia ixx="0.01096" ixy="0" ixz="0" iyy="0.01096" iyz="0" izz="0.01096"/></inertial>
    <collision name="capsule_body"><origin xyz="0 0 0" rpy="0 3.141593 0"/><geometry><cylinder radius="0.06" length="0.12"/></geometry></collision>
    <collision name="capsule_end"><origin xyz="0 0 0.06"/><geometry><sphere radius="0.06"/></geometry></collision>
    <collision name="capsule_end"><origin xyz="0 0 -0.06"/><geometry><sphere radius="0.06"/></geometry></collision>
  </link>
  <link name="panda_link3">
    <inertial><origin xyz="0 0 0"/><mass value="2.38"/><inertia ixx="0.00952" ixy="0" ixz="0" iyy="0.00952" iyz="0" izz="0.00952"/></inertial>
    <collision name="capsule_body"><origin xyz="0 0 -0.145" rpy="0 3.141593 0"/><geometry><cylinder radius="0.06" length="0.15"/></geometry></collision>
    <collision name="capsule_end"><origin xyz="0 0 -0.07"/><geometry><sphere radius="0.06"/></geometry></collision>
    <collision name="capsule_end"><origin xyz="0 0 -0.22"/><geometry><sphere radius="0.06"/></geometry></collision>
  </link>
  <link name="panda_link4">
    <inertial><origin xyz="0 0 0"/><mass value="2.38"/><inertia ixx="0.00952" ixy="0" ixz="0" iyy="0.00952" iyz="0" izz="0.00952"/></inertial>
    <collision name="capsule_body"><origin xyz="0 0 0" rpy="0 3.141593 0"/><geometry><cylinder radius="0.06" length="0.12"/></geometry></collision>
    <collision name="capsule_end"><origin xyz="0 0 0.06"/><geometry><sphere radius="0.06"/></geometry></collision>
    <collision name="capsule_end"><origin xyz="0 0 -0.06"/><geometry><sphere radius="0.06"/></geometry></collision>
  </link>
  <link name="panda_link5">
    <inertial><origin xyz="0 0 0"/><mass value="2.74"/><inertia ixx="0.01096" ixy="0" ixz="0" iyy="0.01096" iyz="0" izz="0.01096"/></inertial>
    <collision name="capsule_body"><origin xyz="0 0 -0.26" rpy="0 3.141593 0"/><geometry><cylinder radius="0.06" length="0.1"/></geometry></collision>
    <collision name="capsule_end"><origin xyz="0 0 -0.21"/><geometry><sphere radius="0.06"/></geometry></collision>
    <collision name="capsule_end"><origin xyz="0 0 -0.31"/><geometry><sphere radius="0.06"/></geometry></collision>
    <collision name="capsule_body"><origin xyz="0 0.08 -0.13" rpy="0 3.141593 0"/><geometry><cylinder radius="0.025" length="0.14"/></geometry></collision>
    <collision name="capsule_end"><origin xyz="0 0.08 -0.06"/><geometry><sphere radius="0.025"/></geometry></collision>
    <collision name="capsule_end"><origin xyz="0 0.08 -0.2"/><geometry><sphere radius="0.025"/></geometry></collision>
  </link>
  <link name="panda_link6">
    <inertial><origin xyz="0 0 0"/><mass value="1.55"/><inertia ixx="0.0062" ixy="0" ixz="0" iyy="0.0062" iyz="0" izz="0.0062"/></inertial>
    <collision name="capsule_body"><origin xyz="0 0 -0.03" rpy="0 3.141593 0"/><geometry><cylinder radius="0.05" length="0.08"/></geometry></collision>
    <collision name="capsule_end"><origin xyz="0 0 0.01"/><geometry><sphere radius="0.05"/></geometry></collision>
    <collision name="capsule_end"><origin xyz="0 0 -0.07"/><geometry><sphere radius="0.05"/></geometry></collision>
  </link>
  <link name="panda_link7">
    <inertial><origin xyz="0 0 0"/><mass value="0.54"/><inertia ixx="0.00216" ixy="0" ixz="0" iyy="0.00216" iyz="0" izz="0.00216"/></inertial>
    <collision name="capsule_body"><origin xyz="0 0 0.01" rpy="0 3.141593 0"/><geometry><cylinder radius="0.04" length="0.14"/></geometry></collision>
    <collision name="capsule_end"><origin xyz="0 0 0.08"/><geometry><sphere radius="0.04"/></geometry></collision>
    <collision name="capsule_end"><origin xyz="0 0 -0.06"/><geometry><sphere radius="0.04"/></geometry></collision>
    <collision name="capsule_body"><origin xyz="0.0425 0.0425 0.082" rpy="0 1.570796 -2.356194"/><geometry><cylinder radius="0.03" length="0.009899"/></geometry></collision>
    <collision name="capsule_end"><origin xyz="0.046 0.046 0.082"/><geometry><sphere radius="0.03"/></geometry></collision>
    <collision name="capsule_end"><origin xyz="0.039 0.039 0.082"/><geometry><sphere radius="0.03"/></geometry></collision>
  </link>
  <link name="panda_link8">
    <inertial><origin xyz="0 0 0"/><mass value="0.01"/><inertia ixx="0.00004" ixy="0" ixz="0" iyy="0.00004" iyz="0" izz="0.00004"/></inertial>
  </link>
  <link name="panda_hand">
    <inertial><origin xyz="0 0 0"/><mass value="0.6544"/><inertia ixx="0.002618" ixy="0" ixz="0" iyy="0.002618" iyz="0" izz="0.002618"/></inertial>
    <collision name="capsule_body"><origin xyz="0 0 0.04" rpy="0 1.570796 1.570796"/><geometry><cylinder radius="0.04" length="0.1"/></geometry></collision>
    <collision name="capsule_end"><origin xyz="0 -0.05 0.04"/><geometry><sphere radius="0.04"/></geometry></collision>
    <collision name="capsule_end"><origin xyz="0 0.05 0.04"/><geometry><sphere radius="0.04"/></geometry></collision>
  </link>
  <link name="panda_hand_tcp">
    <inertial><origin xyz="0 0 0"/><mass value="0.001"/><inertia ixx="0.000004" ixy="0" ixz="0" iyy="0.000004" iyz="0" izz="0.000004"/></inertial>
  </link>
  <link name="panda_leftfinger">
    <inertial><origin xyz="0 0 0"/><mass value="0.0291"/><inertia ixx="0.000116" ixy="0" ixz="0" iyy="0.000116" iyz="0" izz="0.000116"/></inertial>
    <collision name="finger"><origin xyz="0 0.013 0.027"/><geometry><box size="0.021 0.026 0.054"/></geometry></collision>
  </link>
  <link name="panda_rightfinger">
    <inertial><origin xyz="0 0 0"/><mass value="0.0291"/><inertia ixx="0.000116" ixy="0" ixz="0" iyy="0.000116" iyz="0" izz="0.000116"/></inertial>
    <collision name="finger"><origin xyz="0 -0.013 0.027"/><geometry><box size="0.021 0.026 0.054"/></geometry></collision>
  </link>
  <joint name="panda_joint1" type="revolute">
    <parent link="panda_link0"/><child link="panda_link1"/>
    <origin xyz="0 0 0.333" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.8973" upper="2.8973" velocity="2.175" effort="87"/>
  </joint>
  <joint name="panda_joint2" type="revolute">
    <parent link="panda_link1"/><child link="panda_link2"/>
    <origin xyz="0 0 0" rpy="-1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.7628" upper="1.7628" velocity="2.175" effort="87"/>
  </joint>
  <joint name="panda_joint3" type="revolute">
    <parent link="panda_link2"/><child link="panda_link3"/>
    <origin xyz="0 -0.316 0" rpy="1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.8973" upper="2.8973" velocity="2.175" effort="87"/>
  </joint>
  <joint name="panda_joint4" type="revolute">
    <parent link="panda_link3"/><child link="panda_link4"/>
    <origin xyz="0.0825 0 0" rpy="1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.0718" upper="-0.0698" velocity="2.175" effort="87"/>
  </joint>
  <joint name="panda_joint5" type="revolute">
    <parent link="panda_link4"/><child link="panda_link5"/>
    <origin xyz="-0.0825 0.384 0" rpy="-1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.8973" upper="2.8973" velocity="2.61" effort="12"/>
  </joint>
  <joint name="panda_joint6" type="revolute">
    <parent link="panda_link5"/><child link="panda_link6"/>
    <origin xyz="0 0 0" rpy="1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-0.0175" upper="3.7525" velocity="2.61" effort="12"/>
  </joint>
  <joint name="panda_joint7" type="revolute">
    <parent link="panda_link6"/><child link="panda_link7"/>
    <origin xyz="0.088 0 0" rpy="1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.8973" upper="2.8973" velocity="2.61" effort="12"/>
  </joint>
  <joint name="panda_joint8" type="fixed"><parent link="panda_link7"/><child link="panda_link8"/><origin xyz="0 0 0.107" rpy="0 0 0"/></joint>
  <joint name="panda_hand_joint" type="fixed"><parent link="panda_link8"/><child link="panda_hand"/><origin xyz="0 0 0" rpy="0 0 -0.7853981633974483"/></joint>
  <joint name="panda_hand_tcp_joint" type="fixed"><parent link="panda_hand"/><child link="panda_hand_tcp"/><origin xyz="0 0 0.1034" rpy="0 0 0"/></joint>
  <joint name="panda_finger_joint1" type="prismatic">
    <parent link="panda_hand"/><child link="panda_leftfinger"/>
    <origin xyz="0 0 0.0584" rpy="0 0 0"/><axis xyz="0 1 0"/>
    <limit lower="0" upper="0.04" velocity="0.2" effort="20"/>
  </joint>
  <joint name="panda_finger_joint2" type="prismatic">
    <parent link="panda_hand"/><child link="panda_rightfinger"/>
    <origin xyz="0 0 0.0584" rpy="0 0 0"/><axis xyz="0 -1 0"/>
    <limit lower="0" upper="0.04" velocity="0.2" effort="20"/>
    <mimic joint="panda_finger_joint1"/>
  </joint>
</robot>
