<?xml version="1.0"?>
<!-- A UR5-like 6-DOF arm on a base force/torque sensor, written for fts-analyze.
     Kinematics and link masses follow the published UR5 parameters (d1 = 0.089159 m,
     a2 = 0.425 m, a3 = 0.39225 m, d4 = 0.10915 m, d5 = 0.09465 m, d6 = 0.0823 m; masses
     3.7, 8.393, 2.275, 1.219, 1.219, 0.1879 kg); inertias are those of solid cylinders of the
     links' sizes. The root link ft_sensor is the sensor's measuring plate; base_link sits 3 cm
     above it. -->
<robot name="arm6">
  <link name="ft_sensor">
    <inertial><origin xyz="0 0 0.015"/><mass value="0.3"/>
      <inertia ixx="0.00025" iyy="0.00025" izz="0.00045" ixy="0" ixz="0" iyz="0"/></inertial>
  </link>
  <link name="base_link">
    <inertial><origin xyz="0 0 0.03"/><mass value="4.0"/>
      <inertia ixx="0.00443" iyy="0.00443" izz="0.0072" ixy="0" ixz="0" iyz="0"/></inertial>
  </link>
  <link name="shoulder_link">
    <inertial><origin xyz="0 0 0"/><mass value="3.7"/>
      <inertia ixx="0.010267" iyy="0.010267" izz="0.00666" ixy="0" ixz="0" iyz="0"/></inertial>
  </link>
  <link name="upper_arm_link">
    <inertial><origin xyz="0 0 0.28"/><mass value="8.393"/>
      <inertia ixx="0.22689" iyy="0.22689" izz="0.0151074" ixy="0" ixz="0" iyz="0"/></inertial>
  </link>
  <link name="forearm_link">
    <inertial><origin xyz="0 0 0.25"/><mass value="2.275"/>
      <inertia ixx="0.049443" iyy="0.049443" izz="0.004095" ixy="0" ixz="0" iyz="0"/></inertial>
  </link>
  <link name="wrist_1_link">
    <inertial><origin xyz="0 0.093 0"/><mass value="1.219"/>
      <inertia ixx="0.00195" iyy="0.000975" izz="0.00195" ixy="0" ixz="0" iyz="0"/></inertial>
  </link>
  <link name="wrist_2_link">
    <inertial><origin xyz="0 0 0.09465"/><mass value="1.219"/>
      <inertia ixx="0.00195" iyy="0.00195" izz="0.000975" ixy="0" ixz="0" iyz="0"/></inertial>
  </link>
  <link name="wrist_3_link">
    <inertial><origin xyz="0 0.0650 0"/><mass value="0.1879"/>
      <inertia ixx="0.000132" iyy="0.00019" izz="0.000132" ixy="0" ixz="0" iyz="0"/></inertial>
  </link>
  <link name="tool0"/>

  <joint name="sensor_mount" type="fixed">
    <parent link="ft_sensor"/><child link="base_link"/><origin xyz="0 0 0.03"/>
  </joint>
  <joint name="shoulder_pan_joint" type="revolute">
    <parent link="base_link"/><child link="shoulder_link"/>
    <origin xyz="0 0 0.089159"/><axis xyz="0 0 1"/>
    <limit lower="-6.2832" upper="6.2832" effort="150" velocity="3.15"/>
  </joint>
  <joint name="shoulder_lift_joint" type="revolute">
    <parent link="shoulder_link"/><child link="upper_arm_link"/>
    <origin xyz="0 0.13585 0" rpy="0 1.5707963267948966 0"/><axis xyz="0 1 0"/>
    <limit lower="-6.2832" upper="6.2832" effort="150" velocity="3.15"/>
  </joint>
  <joint name="elbow_joint" type="revolute">
    <parent link="upper_arm_link"/><child link="forearm_link"/>
    <origin xyz="0 -0.1197 0.425"/><axis xyz="0 1 0"/>
    <limit lower="-3.1416" upper="3.1416" effort="150" velocity="3.15"/>
  </joint>
  <joint name="wrist_1_joint" type="revolute">
    <parent link="forearm_link"/><child link="wrist_1_link"/>
    <origin xyz="0 0 0.39225" rpy="0 1.5707963267948966 0"/><axis xyz="0 1 0"/>
    <limit lower="-6.2832" upper="6.2832" effort="28" velocity="3.2"/>
  </joint>
  <joint name="wrist_2_joint" type="revolute">
    <parent link="wrist_1_link"/><child link="wrist_2_link"/>
    <origin xyz="0 0.093 0"/><axis xyz="0 0 1"/>
    <limit lower="-6.2832" upper="6.2832" effort="28" velocity="3.2"/>
  </joint>
  <joint name="wrist_3_joint" type="revolute">
    <parent link="wrist_2_link"/><child link="wrist_3_link"/>
    <origin xyz="0 0 0.09465"/><axis xyz="0 1 0"/>
    <limit lower="-6.2832" upper="6.2832" effort="28" velocity="3.2"/>
  </joint>
  <joint name="tool0_fixed_joint" type="fixed">
    <parent link="wrist_3_link"/><child link="tool0"/>
    <origin xyz="0 0.0823 0" rpy="-1.5707963267948966 0 0"/>
  </joint>
</robot>
