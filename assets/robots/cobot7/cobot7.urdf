<?xml version="1.0"?>
<!--
  cobot7: a 7-joint collaborative arm written for safecell, dimensioned like
  the common 7-DOF cobots (0.80 m from the shoulder to the wrist centre,
  about 20 kg, joint limits and speeds of that class). It is safecell's
  own design, not any vendor's: primitives only, so it needs no meshes.
  Units m, rad, rad/s, kg.

  Chain: base_link (on a table or pedestal), link_1..link_7 on joints
  joint_1..joint_7 whose axes alternate Z, Y, Z, Y, Z, Y, Z; at q = 0 the
  arm stands straight up. The shoulder (joint_2) is 0.34 m above the base,
  the elbow (joint_4) 0.40 m above it, the wrist (joint_6) 0.40 m above
  that; the flange is 0.126 m beyond the wrist, and "tcp" is the tip of a
  0.12 m parallel gripper on it.
-->
<robot name="cobot7">
  <material name="cobot_white"><color rgba="0.90 0.91 0.90 1"/></material>
  <material name="cobot_grey"><color rgba="0.30 0.32 0.35 1"/></material>
  <material name="cobot_blue"><color rgba="0.16 0.44 0.82 1"/></material>

  <link name="base_link">
    <!-- base housing, standing on the table top -->
    <visual>
      <origin xyz="0 0 0.08" rpy="0 0 0"/>
      <geometry><cylinder radius="0.11" length="0.16"/></geometry>
      <material name="cobot_grey"/>
    </visual>
    <collision>
      <origin xyz="0 0 0.08" rpy="0 0 0"/>
      <geometry><cylinder radius="0.11" length="0.16"/></geometry>
    </collision>
    <inertial>
      <origin xyz="0 0 0.08" rpy="0 0 0"/>
      <mass value="4.0"/>
      <inertia ixx="0.02063" ixy="0" ixz="0" iyy="0.02063" iyz="0" izz="0.02420"/>
    </inertial>
  </link>

  <link name="link_1">
    <!-- column from joint_1 to the shoulder -->
    <visual>
      <origin xyz="0 0 0.08" rpy="0 0 0"/>
      <geometry><cylinder radius="0.075" length="0.16"/></geometry>
      <material name="cobot_white"/>
    </visual>
    <collision>
      <origin xyz="0 0 0.08" rpy="0 0 0"/>
      <geometry><cylinder radius="0.075" length="0.16"/></geometry>
    </collision>
    <!-- shoulder housing (joint_2 along Y) -->
    <visual>
      <origin xyz="0 0 0.18" rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.078" length="0.17"/></geometry>
      <material name="cobot_blue"/>
    </visual>
    <collision>
      <origin xyz="0 0 0.18" rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.078" length="0.17"/></geometry>
    </collision>
    <inertial>
      <origin xyz="0 0 0.1" rpy="0 0 0"/>
      <mass value="3.5"/>
      <inertia ixx="0.01659" ixy="0" ixz="0" iyy="0.01659" iyz="0" izz="0.00984"/>
    </inertial>
  </link>

  <link name="link_2">
    <!-- upper arm, first half -->
    <visual>
      <origin xyz="0 0 0.11" rpy="0 0 0"/>
      <geometry><cylinder radius="0.068" length="0.14"/></geometry>
      <material name="cobot_white"/>
    </visual>
    <collision>
      <origin xyz="0 0 0.11" rpy="0 0 0"/>
      <geometry><cylinder radius="0.068" length="0.14"/></geometry>
    </collision>
    <inertial>
      <origin xyz="0 0 0.1" rpy="0 0 0"/>
      <mass value="3.5"/>
      <inertia ixx="0.01571" ixy="0" ixz="0" iyy="0.01571" iyz="0" izz="0.00809"/>
    </inertial>
  </link>

  <link name="link_3">
    <!-- upper arm, second half -->
    <visual>
      <origin xyz="0 0 0.09" rpy="0 0 0"/>
      <geometry><cylinder radius="0.068" length="0.14"/></geometry>
      <material name="cobot_white"/>
    </visual>
    <collision>
      <origin xyz="0 0 0.09" rpy="0 0 0"/>
      <geometry><cylinder radius="0.068" length="0.14"/></geometry>
    </collision>
    <!-- elbow housing (joint_4 along Y) -->
    <visual>
      <origin xyz="0 0 0.2" rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.07" length="0.15"/></geometry>
      <material name="cobot_blue"/>
    </visual>
    <collision>
      <origin xyz="0 0 0.2" rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.07" length="0.15"/></geometry>
    </collision>
    <inertial>
      <origin xyz="0 0 0.1" rpy="0 0 0"/>
      <mass value="3.0"/>
      <inertia ixx="0.01347" ixy="0" ixz="0" iyy="0.01347" iyz="0" izz="0.00694"/>
    </inertial>
  </link>

  <link name="link_4">
    <!-- forearm, first half -->
    <visual>
      <origin xyz="0 0 0.11" rpy="0 0 0"/>
      <geometry><cylinder radius="0.062" length="0.14"/></geometry>
      <material name="cobot_white"/>
    </visual>
    <collision>
      <origin xyz="0 0 0.11" rpy="0 0 0"/>
      <geometry><cylinder radius="0.062" length="0.14"/></geometry>
    </collision>
    <inertial>
      <origin xyz="0 0 0.1" rpy="0 0 0"/>
      <mass value="2.5"/>
      <inertia ixx="0.01074" ixy="0" ixz="0" iyy="0.01074" iyz="0" izz="0.00481"/>
    </inertial>
  </link>

  <link name="link_5">
    <!-- forearm, second half -->
    <visual>
      <origin xyz="0 0 0.09" rpy="0 0 0"/>
      <geometry><cylinder radius="0.06" length="0.14"/></geometry>
      <material name="cobot_white"/>
    </visual>
    <collision>
      <origin xyz="0 0 0.09" rpy="0 0 0"/>
      <geometry><cylinder radius="0.06" length="0.14"/></geometry>
    </collision>
    <!-- wrist housing (joint_6 along Y) -->
    <visual>
      <origin xyz="0 0 0.2" rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.06" length="0.13"/></geometry>
      <material name="cobot_blue"/>
    </visual>
    <collision>
      <origin xyz="0 0 0.2" rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.06" length="0.13"/></geometry>
    </collision>
    <inertial>
      <origin xyz="0 0 0.1" rpy="0 0 0"/>
      <mass value="1.8"/>
      <inertia ixx="0.00762" ixy="0" ixz="0" iyy="0.00762" iyz="0" izz="0.00324"/>
    </inertial>
  </link>

  <link name="link_6">
    <!-- wrist to joint_7 -->
    <visual>
      <origin xyz="0 0 0.055" rpy="0 0 0"/>
      <geometry><cylinder radius="0.052" length="0.05"/></geometry>
      <material name="cobot_white"/>
    </visual>
    <collision>
      <origin xyz="0 0 0.055" rpy="0 0 0"/>
      <geometry><cylinder radius="0.052" length="0.05"/></geometry>
    </collision>
    <inertial>
      <origin xyz="0 0 0.04" rpy="0 0 0"/>
      <mass value="1.2"/>
      <inertia ixx="0.00145" ixy="0" ixz="0" iyy="0.00145" iyz="0" izz="0.00162"/>
    </inertial>
  </link>

  <link name="link_7">
    <!-- flange -->
    <visual>
      <origin xyz="0 0 0.023" rpy="0 0 0"/>
      <geometry><cylinder radius="0.045" length="0.046"/></geometry>
      <material name="cobot_grey"/>
    </visual>
    <collision>
      <origin xyz="0 0 0.023" rpy="0 0 0"/>
      <geometry><cylinder radius="0.045" length="0.046"/></geometry>
    </collision>
    <inertial>
      <origin xyz="0 0 0.023" rpy="0 0 0"/>
      <mass value="0.4"/>
      <inertia ixx="0.00027" ixy="0" ixz="0" iyy="0.00027" iyz="0" izz="0.00040"/>
    </inertial>
  </link>

  <link name="gripper">
    <!-- gripper body -->
    <visual>
      <origin xyz="0 0 0.03" rpy="0 0 0"/>
      <geometry><cylinder radius="0.04" length="0.06"/></geometry>
      <material name="cobot_grey"/>
    </visual>
    <collision>
      <origin xyz="0 0 0.03" rpy="0 0 0"/>
      <geometry><cylinder radius="0.04" length="0.06"/></geometry>
    </collision>
    <!-- fingers -->
    <visual>
      <origin xyz="0 0.02 0.09" rpy="0 0 0"/>
      <geometry><box size="0.02 0.012 0.06"/></geometry>
      <material name="cobot_grey"/>
    </visual>
    <visual>
      <origin xyz="0 -0.02 0.09" rpy="0 0 0"/>
      <geometry><box size="0.02 0.012 0.06"/></geometry>
      <material name="cobot_grey"/>
    </visual>
    <collision>
      <origin xyz="0 0 0.09" rpy="0 0 0"/>
      <geometry><box size="0.02 0.052 0.06"/></geometry>
    </collision>
    <inertial>
      <origin xyz="0 0 0.05" rpy="0 0 0"/>
      <mass value="0.5"/>
      <inertia ixx="0.00062" ixy="0" ixz="0" iyy="0.00062" iyz="0" izz="0.00040"/>
    </inertial>
  </link>

  <link name="flange"/>
  <link name="tcp"/>

  <joint name="joint_1" type="revolute">
    <parent link="base_link"/>
    <child link="link_1"/>
    <origin xyz="0 0 0.16" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.9671" upper="2.9671" velocity="1.7104" effort="176"/>
  </joint>
  <joint name="joint_2" type="revolute">
    <parent link="link_1"/>
    <child link="link_2"/>
    <origin xyz="0 0 0.18" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.0944" upper="2.0944" velocity="1.7104" effort="176"/>
  </joint>
  <joint name="joint_3" type="revolute">
    <parent link="link_2"/>
    <child link="link_3"/>
    <origin xyz="0 0 0.2" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.9671" upper="2.9671" velocity="1.7453" effort="110"/>
  </joint>
  <joint name="joint_4" type="revolute">
    <parent link="link_3"/>
    <child link="link_4"/>
    <origin xyz="0 0 0.2" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.0944" upper="2.0944" velocity="2.2689" effort="110"/>
  </joint>
  <joint name="joint_5" type="revolute">
    <parent link="link_4"/>
    <child link="link_5"/>
    <origin xyz="0 0 0.2" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.9671" upper="2.9671" velocity="2.4435" effort="110"/>
  </joint>
  <joint name="joint_6" type="revolute">
    <parent link="link_5"/>
    <child link="link_6"/>
    <origin xyz="0 0 0.2" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.0944" upper="2.0944" velocity="3.1416" effort="40"/>
  </joint>
  <joint name="joint_7" type="revolute">
    <parent link="link_6"/>
    <child link="link_7"/>
    <origin xyz="0 0 0.08" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.0543" upper="3.0543" velocity="3.1416" effort="40"/>
  </joint>
  <joint name="flange_joint" type="fixed">
    <parent link="link_7"/>
    <child link="flange"/>
    <origin xyz="0 0 0.046" rpy="0 0 0"/>
  </joint>
  <joint name="gripper_joint" type="fixed">
    <parent link="flange"/>
    <child link="gripper"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
  </joint>
  <joint name="tcp_joint" type="fixed">
    <parent link="gripper"/>
    <child link="tcp"/>
    <origin xyz="0 0 0.12" rpy="0 0 0"/>
  </joint>
</robot>
