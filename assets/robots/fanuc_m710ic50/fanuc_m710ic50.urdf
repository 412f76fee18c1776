<?xml version="1.0"?>
<!--
  FANUC M-710iC/50, written for safecell from public kinematic facts
  (joint origins, axes, limits and speeds as in the ROS-Industrial
  description; see ../../../../shared/PAPER.md). The geometry is safecell's
  own: primitives shaped after the published link envelopes, not the vendor
  meshes. Units m, rad, rad/s.

  Beyond the ROS-Industrial chain (base_link, link_1..link_6, flange, tool0)
  this file adds a suction gripper fixed on tool0 and a "tcp" frame at the
  suction cup, 0.15 m along tool0's Z axis: the tool the paper's tests use.
-->
<robot name="fanuc_m710ic50">
  <material name="fanuc_yellow"><color rgba="0.96 0.76 0.13 1"/></material>
  <material name="fanuc_black"><color rgba="0.15 0.15 0.15 1"/></material>
  <material name="gripper_grey"><color rgba="0.42 0.44 0.47 1"/></material>

  <link name="base_link">
    <!-- floor plate -->
    <visual>
      <origin xyz="-0.0425 -0.001 0.03" rpy="0 0 0"/>
      <geometry><box size="0.535 0.552 0.06"/></geometry>
      <material name="fanuc_black"/>
    </visual>
    <!-- J1 drum -->
    <visual>
      <origin xyz="0 0 0.163" rpy="0 0 0"/>
      <geometry><cylinder radius="0.25" length="0.206"/></geometry>
      <material name="fanuc_black"/>
    </visual>
    <collision>
      <origin xyz="-0.0425 -0.001 0.03" rpy="0 0 0"/>
      <geometry><box size="0.535 0.552 0.06"/></geometry>
    </collision>
    <collision>
      <origin xyz="0 0 0.163" rpy="0 0 0"/>
      <geometry><cylinder radius="0.25" length="0.206"/></geometry>
    </collision>
  </link>

  <link name="link_1">
    <!-- turntable -->
    <visual>
      <origin xyz="0 0 -0.259" rpy="0 0 0"/>
      <geometry><cylinder radius="0.24" length="0.218"/></geometry>
      <material name="fanuc_yellow"/>
    </visual>
    <!-- turret body -->
    <visual>
      <origin xyz="0.04 0 -0.06" rpy="0 0 0"/>
      <geometry><box size="0.42 0.40 0.26"/></geometry>
      <material name="fanuc_yellow"/>
    </visual>
    <!-- J2 housing and motor, along Y through the shoulder axis -->
    <visual>
      <origin xyz="0.15 0.025 0" rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.17" length="0.63"/></geometry>
      <material name="fanuc_yellow"/>
    </visual>
    <!-- J1 motor at the back -->
    <visual>
      <origin xyz="-0.17 -0.12 -0.12" rpy="0 0 0"/>
      <geometry><cylinder radius="0.07" length="0.22"/></geometry>
      <material name="fanuc_black"/>
    </visual>
    <collision>
      <origin xyz="0 0 -0.259" rpy="0 0 0"/>
      <geometry><cylinder radius="0.24" length="0.218"/></geometry>
    </collision>
    <collision>
      <origin xyz="0.04 0 -0.06" rpy="0 0 0"/>
      <geometry><box size="0.42 0.40 0.26"/></geometry>
    </collision>
    <collision>
      <origin xyz="0.15 0.025 0" rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.17" length="0.63"/></geometry>
    </collision>
  </link>

  <link name="link_2">
    <!-- upper arm beam, offset to +Y beside the turret -->
    <visual>
      <origin xyz="0 0.1425 0.435" rpy="0 0 0"/>
      <geometry><box size="0.22 0.205 0.87"/></geometry>
      <material name="fanuc_yellow"/>
    </visual>
    <visual>
      <origin xyz="0 0.1425 0" rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.157" length="0.225"/></geometry>
      <material name="fanuc_yellow"/>
    </visual>
    <visual>
      <origin xyz="0 0.1425 0.87" rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.13" length="0.225"/></geometry>
      <material name="fanuc_yellow"/>
    </visual>
    <collision>
      <origin xyz="0 0.1425 0.435" rpy="0 0 0"/>
      <geometry><box size="0.22 0.205 0.87"/></geometry>
    </collision>
    <collision>
      <origin xyz="0 0.1425 0" rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.157" length="0.225"/></geometry>
    </collision>
    <collision>
      <origin xyz="0 0.1425 0.87" rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.13" length="0.225"/></geometry>
    </collision>
  </link>

  <link name="link_3">
    <!-- J3 boss on the -Y side of the elbow -->
    <visual>
      <origin xyz="0 -0.0945 0" rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.132" length="0.249"/></geometry>
      <material name="fanuc_yellow"/>
    </visual>
    <!-- forearm root housing around the J4 axis -->
    <visual>
      <origin xyz="0.035 -0.0025 0.17" rpy="0 0 0"/>
      <geometry><box size="0.51 0.315 0.26"/></geometry>
      <material name="fanuc_yellow"/>
    </visual>
    <!-- J4-J6 motors at the back of the forearm -->
    <visual>
      <origin xyz="-0.17 -0.05 0.17" rpy="0 1.5707963267948966 0"/>
      <geometry><cylinder radius="0.09" length="0.10"/></geometry>
      <material name="fanuc_black"/>
    </visual>
    <collision>
      <origin xyz="0 -0.0945 0" rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.132" length="0.249"/></geometry>
    </collision>
    <collision>
      <origin xyz="0.035 -0.0025 0.17" rpy="0 0 0"/>
      <geometry><box size="0.51 0.315 0.26"/></geometry>
    </collision>
  </link>

  <link name="link_4">
    <!-- forearm tube along X -->
    <visual>
      <origin xyz="0.62 -0.016 0" rpy="0 1.5707963267948966 0"/>
      <geometry><cylinder radius="0.084" length="0.66"/></geometry>
      <material name="fanuc_yellow"/>
    </visual>
    <!-- wrist fork -->
    <visual>
      <origin xyz="1.0 -0.016 0" rpy="0 0 0"/>
      <geometry><box size="0.20 0.194 0.14"/></geometry>
      <material name="fanuc_yellow"/>
    </visual>
    <collision>
      <origin xyz="0.62 -0.016 0" rpy="0 1.5707963267948966 0"/>
      <geometry><cylinder radius="0.084" length="0.66"/></geometry>
    </collision>
    <collision>
      <origin xyz="1.0 -0.016 0" rpy="0 0 0"/>
      <geometry><box size="0.20 0.194 0.14"/></geometry>
    </collision>
  </link>

  <link name="link_5">
    <!-- J5 hub along Y -->
    <visual>
      <origin xyz="0 0.012 0" rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.085" length="0.164"/></geometry>
      <material name="fanuc_yellow"/>
    </visual>
    <!-- wrist body towards the flange -->
    <visual>
      <origin xyz="0.0765 0 0" rpy="0 1.5707963267948966 0"/>
      <geometry><cylinder radius="0.068" length="0.153"/></geometry>
      <material name="fanuc_yellow"/>
    </visual>
    <collision>
      <origin xyz="0 0.012 0" rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.085" length="0.164"/></geometry>
    </collision>
    <collision>
      <origin xyz="0.0765 0 0" rpy="0 1.5707963267948966 0"/>
      <geometry><cylinder radius="0.068" length="0.153"/></geometry>
    </collision>
  </link>

  <link name="link_6">
    <!-- flange disc -->
    <visual>
      <origin xyz="-0.012 0 0" rpy="0 1.5707963267948966 0"/>
      <geometry><cylinder radius="0.062" length="0.02"/></geometry>
      <material name="fanuc_black"/>
    </visual>
    <collision>
      <origin xyz="-0.012 0 0" rpy="0 1.5707963267948966 0"/>
      <geometry><cylinder radius="0.062" length="0.02"/></geometry>
    </collision>
  </link>

  <link name="flange"/>
  <link name="tool0"/>

  <link name="gripper">
    <!-- suction gripper body along tool0's Z -->
    <visual>
      <origin xyz="0 0 0.05" rpy="0 0 0"/>
      <geometry><cylinder radius="0.045" length="0.10"/></geometry>
      <material name="gripper_grey"/>
    </visual>
    <!-- suction cup -->
    <visual>
      <origin xyz="0 0 0.125" rpy="0 0 0"/>
      <geometry><cylinder radius="0.032" length="0.05"/></geometry>
      <material name="fanuc_black"/>
    </visual>
    <collision>
      <origin xyz="0 0 0.075" rpy="0 0 0"/>
      <geometry><cylinder radius="0.045" length="0.15"/></geometry>
    </collision>
  </link>

  <link name="tcp"/>

  <joint name="joint_1" type="revolute">
    <origin xyz="0 0 0.565" rpy="0 0 0"/>
    <parent link="base_link"/>
    <child link="link_1"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.1415" upper="3.1415" effort="0" velocity="3.0543"/>
  </joint>
  <joint name="joint_2" type="revolute">
    <origin xyz="0.150 0 0" rpy="0 0 0"/>
    <parent link="link_1"/>
    <child link="link_2"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1.5707" upper="2.3561" effort="0" velocity="3.0543"/>
  </joint>
  <joint name="joint_3" type="revolute">
    <origin xyz="0 0 0.870" rpy="0 0 0"/>
    <parent link="link_2"/>
    <child link="link_3"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-2.7925" upper="4.8869" effort="0" velocity="3.0543"/>
  </joint>
  <joint name="joint_4" type="revolute">
    <origin xyz="0 0 0.170" rpy="0 0 0"/>
    <parent link="link_3"/>
    <child link="link_4"/>
    <axis xyz="-1 0 0"/>
    <limit lower="-6.2830" upper="6.2830" effort="0" velocity="4.3633"/>
  </joint>
  <joint name="joint_5" type="revolute">
    <origin xyz="1.016 0 0" rpy="0 0 0"/>
    <parent link="link_4"/>
    <child link="link_5"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-2.1816" upper="2.1816" effort="0" velocity="4.3633"/>
  </joint>
  <joint name="joint_6" type="revolute">
    <origin xyz="0.175 0 0" rpy="0 0 0"/>
    <parent link="link_5"/>
    <child link="link_6"/>
    <axis xyz="-1 0 0"/>
    <limit lower="-6.2831" upper="6.2831" effort="0" velocity="6.1959"/>
  </joint>
  <joint name="joint_6-flange" type="fixed">
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <parent link="link_6"/>
    <child link="flange"/>
  </joint>
  <joint name="flange-tool0" type="fixed">
    <origin xyz="0 0 0" rpy="3.141592653589793 -1.5707963267948966 0"/>
    <parent link="flange"/>
    <child link="tool0"/>
  </joint>
  <joint name="tool0-gripper" type="fixed">
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <parent link="tool0"/>
    <child link="gripper"/>
  </joint>
  <joint name="gripper-tcp" type="fixed">
    <origin xyz="0 0 0.15" rpy="0 0 0"/>
    <parent link="gripper"/>
    <child link="tcp"/>
  </joint>
</robot>
