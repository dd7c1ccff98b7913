<?xml version="1.0"?>
<robot name="puma560">
  <link name="link0"/>
  <joint name="joint1" type="revolute">
    <parent link="link0"/>
    <child link="link1_rotor"/>
    <origin xyz="0.0 0.0 0.0" rpy="0.0 0.0 0.0"/>
    <axis xyz="0.0 0.0 1.0"/>
    <limit lower="-2.792526803190927" upper="2.792526803190927" effort="1e6" velocity="1e3"/>
    <dynamics damping="5.801821768" friction="25.9836065"/>
  </joint>
  <link name="link1_rotor">
    <visual>
      <origin xyz="0.0 0.0 0.0" rpy="0.0 0.0 0.0"/>
      <geometry><sphere radius="0.04"/></geometry>
    </visual>
    <collision>
      <origin xyz="0.0 0.0 0.0" rpy="0.0 0.0 0.0"/>
      <geometry><sphere radius="0.04"/></geometry>
    </collision>
  </link>
  <joint name="link1_dh" type="fixed">
    <parent link="link1_rotor"/>
    <child link="link1"/>
    <origin xyz="0.0 0.0 0.0" rpy="1.570796326794897 0.0 0.0"/>
  </joint>
  <link name="link1">
    <inertial>
      <origin xyz="0.0 0.0 0.0" rpy="0 0 0"/>
      <mass value="1.0"/>
      <inertia ixx="0.175" ixy="0.0" ixz="0.0" iyy="0.35" iyz="0.0" izz="0.175"/>
    </inertial>
  </link>
  <joint name="joint2" type="revolute">
    <parent link="link1"/>
    <child link="link2_rotor"/>
    <origin xyz="0.0 0.0 0.0" rpy="0.0 0.0 0.0"/>
    <axis xyz="0.0 0.0 1.0"/>
    <limit lower="-0.785398163397448" upper="3.926990816987241" effort="1e6" velocity="1e3"/>
    <dynamics damping="9.496868642" friction="10.6197775"/>
  </joint>
  <link name="link2_rotor">
    <visual>
      <origin xyz="0.2159 0.0 0.0" rpy="0.0 1.570796326794897 0.0"/>
      <geometry><cylinder radius="0.04" length="0.4318"/></geometry>
    </visual>
    <collision>
      <origin xyz="0.2159 0.0 0.0" rpy="0.0 1.570796326794897 0.0"/>
      <geometry><cylinder radius="0.04" length="0.4318"/></geometry>
    </collision>
  </link>
  <joint name="link2_dh" type="fixed">
    <parent link="link2_rotor"/>
    <child link="link2"/>
    <origin xyz="0.4318 0.0 0.0" rpy="0.0 0.0 0.0"/>
  </joint>
  <link name="link2">
    <inertial>
      <origin xyz="-0.3638 0.006 0.2275" rpy="0 0 0"/>
      <mass value="17.4"/>
      <inertia ixx="0.13" ixy="0.0" ixz="0.0" iyy="0.524" iyz="0.0" izz="0.539"/>
    </inertial>
  </link>
  <joint name="joint3" type="revolute">
    <parent link="link2"/>
    <child link="link3_rotor"/>
    <origin xyz="0.0 0.0 0.0" rpy="0.0 0.0 0.0"/>
    <axis xyz="0.0 0.0 1.0"/>
    <limit lower="-3.926990816987241" upper="0.785398163397448" effort="1e6" velocity="1e3"/>
    <dynamics damping="3.98042599" friction="6.36419655"/>
  </joint>
  <link name="link3_rotor">
    <visual>
      <origin xyz="0.01015 0.0 0.075025" rpy="-0.134471795282162 0.0 -1.570796326794897"/>
      <geometry><cylinder radius="0.04" length="0.151416949183372"/></geometry>
    </visual>
    <collision>
      <origin xyz="0.01015 0.0 0.075025" rpy="-0.134471795282162 0.0 -1.570796326794897"/>
      <geometry><cylinder radius="0.04" length="0.151416949183372"/></geometry>
    </collision>
  </link>
  <joint name="link3_dh" type="fixed">
    <parent link="link3_rotor"/>
    <child link="link3"/>
    <origin xyz="0.0203 0.0 0.15005" rpy="-1.570796326794897 0.0 0.0"/>
  </joint>
  <link name="link3">
    <inertial>
      <origin xyz="-0.0203 -0.0141 0.07" rpy="0 0 0"/>
      <mass value="4.8"/>
      <inertia ixx="0.066" ixy="0.0" ixz="0.0" iyy="0.086" iyz="0.0" izz="0.02"/>
    </inertial>
  </link>
  <joint name="joint4" type="revolute">
    <parent link="link3"/>
    <child link="link4_rotor"/>
    <origin xyz="0.0 0.0 0.0" rpy="0.0 0.0 0.0"/>
    <axis xyz="0.0 0.0 1.0"/>
    <limit lower="-1.919862177193763" upper="2.96705972839036" effort="1e6" velocity="1e3"/>
    <dynamics damping="0.41164523" friction="1.06831142"/>
  </joint>
  <link name="link4_rotor">
    <visual>
      <origin xyz="0.0 0.0 0.2159" rpy="0.0 0.0 -1.570796326794897"/>
      <geometry><cylinder radius="0.04" length="0.4318"/></geometry>
    </visual>
    <collision>
      <origin xyz="0.0 0.0 0.2159" rpy="0.0 0.0 -1.570796326794897"/>
      <geometry><cylinder radius="0.04" length="0.4318"/></geometry>
    </collision>
  </link>
  <joint name="link4_dh" type="fixed">
    <parent link="link4_rotor"/>
    <child link="link4"/>
    <origin xyz="0.0 0.0 0.4318" rpy="1.570796326794897 0.0 0.0"/>
  </joint>
  <link name="link4">
    <inertial>
      <origin xyz="0.0 0.019 0.0" rpy="0 0 0"/>
      <mass value="0.82"/>
      <inertia ixx="0.0018" ixy="0.0" ixz="0.0" iyy="0.0013" iyz="0.0" izz="0.0018"/>
    </inertial>
  </link>
  <joint name="joint5" type="revolute">
    <parent link="link4"/>
    <child link="link5_rotor"/>
    <origin xyz="0.0 0.0 0.0" rpy="0.0 0.0 0.0"/>
    <axis xyz="0.0 0.0 1.0"/>
    <limit lower="-1.74532925199433" upper="1.74532925199433" effort="1e6" velocity="1e3"/>
    <dynamics damping="0.427283021" friction="0.85444524"/>
  </joint>
  <link name="link5_rotor">
    <visual>
      <origin xyz="0.0 0.0 0.0" rpy="0.0 0.0 0.0"/>
      <geometry><sphere radius="0.04"/></geometry>
    </visual>
    <collision>
      <origin xyz="0.0 0.0 0.0" rpy="0.0 0.0 0.0"/>
      <geometry><sphere radius="0.04"/></geometry>
    </collision>
  </link>
  <joint name="link5_dh" type="fixed">
    <parent link="link5_rotor"/>
    <child link="link5"/>
    <origin xyz="0.0 0.0 0.0" rpy="-1.570796326794897 0.0 0.0"/>
  </joint>
  <link name="link5">
    <inertial>
      <origin xyz="0.0 0.0 0.0" rpy="0 0 0"/>
      <mass value="0.34"/>
      <inertia ixx="0.0003" ixy="0.0" ixz="0.0" iyy="0.0004" iyz="0.0" izz="0.0003"/>
    </inertial>
  </link>
  <joint name="joint6" type="revolute">
    <parent link="link5"/>
    <child link="link6_rotor"/>
    <origin xyz="0.0 0.0 0.0" rpy="0.0 0.0 0.0"/>
    <axis xyz="0.0 0.0 1.0"/>
    <limit lower="-4.642575810304916" upper="4.642575810304916" effort="1e6" velocity="1e3"/>
    <dynamics damping="0.215823253" friction="0.55443978"/>
  </joint>
  <link name="link6_rotor">
    <visual>
      <origin xyz="0.0 0.0 0.0" rpy="0.0 0.0 0.0"/>
      <geometry><sphere radius="0.04"/></geometry>
    </visual>
    <collision>
      <origin xyz="0.0 0.0 0.0" rpy="0.0 0.0 0.0"/>
      <geometry><sphere radius="0.04"/></geometry>
    </collision>
  </link>
  <joint name="link6_dh" type="fixed">
    <parent link="link6_rotor"/>
    <child link="link6"/>
    <origin xyz="0.0 0.0 0.0" rpy="0.0 0.0 0.0"/>
  </joint>
  <link name="link6">
    <inertial>
      <origin xyz="0.0 0.0 0.032" rpy="0 0 0"/>
      <mass value="0.09"/>
      <inertia ixx="0.00015" ixy="0.0" ixz="0.0" iyy="0.00015" iyz="0.0" izz="4e-05"/>
    </inertial>
    <visual>
      <origin xyz="0.0 0.0 0.0125" rpy="0.0 0.0 -1.570796326794897"/>
      <geometry><cylinder radius="0.027" length="0.025"/></geometry>
    </visual>
    <collision>
      <origin xyz="0.0 0.0 0.0125" rpy="0.0 0.0 -1.570796326794897"/>
      <geometry><cylinder radius="0.027" length="0.025"/></geometry>
    </collision>
    <visual>
      <origin xyz="0.0 0.0 0.0375" rpy="0.0 0.0 -1.570796326794897"/>
      <geometry><cylinder radius="0.021" length="0.025"/></geometry>
    </visual>
    <collision>
      <origin xyz="0.0 0.0 0.0375" rpy="0.0 0.0 -1.570796326794897"/>
      <geometry><cylinder radius="0.021" length="0.025"/></geometry>
    </collision>
    <visual>
      <origin xyz="0.0 0.0 0.0625" rpy="0.0 0.0 -1.570796326794897"/>
      <geometry><cylinder radius="0.015" length="0.025"/></geometry>
    </visual>
    <collision>
      <origin xyz="0.0 0.0 0.0625" rpy="0.0 0.0 -1.570796326794897"/>
      <geometry><cylinder radius="0.015" length="0.025"/></geometry>
    </collision>
    <visual>
      <origin xyz="0.0 0.0 0.0875" rpy="0.0 0.0 -1.570796326794897"/>
      <geometry><cylinder radius="0.009" length="0.025"/></geometry>
    </visual>
    <collision>
      <origin xyz="0.0 0.0 0.0875" rpy="0.0 0.0 -1.570796326794897"/>
      <geometry><cylinder radius="0.009" length="0.025"/></geometry>
    </collision>
  </link>
  <joint name="tool_mount" type="fixed">
    <parent link="link6"/>
    <child link="tool"/>
    <origin xyz="0 0 0.1" rpy="0 0 0"/>
  </joint>
  <link name="tool"/>
</robot>
