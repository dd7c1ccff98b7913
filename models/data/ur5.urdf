<?xml version="1.0"?>
<robot name="ur5">
  <link name="link0"/>
  <joint name="joint1" type="revolute">
    <parent link="link0"/>
    <child link="link1_rotor"/>
    <origin xyz="0.0 0.0 0.0" rpy="0.0 0.0 0.0"/>
    <axis xyz="0.0 0.0 1.0"/>
    <limit lower="-6.283185307179586" upper="6.283185307179586" effort="150.0" velocity="3.141592653589793"/>
  </joint>
  <link name="link1_rotor">
    <visual>
      <origin xyz="0.0 0.0 0.0445795" rpy="0.0 0.0 -1.570796326794897"/>
      <geometry><cylinder radius="0.04" length="0.089159"/></geometry>
    </visual>
    <collision>
      <origin xyz="0.0 0.0 0.0445795" rpy="0.0 0.0 -1.570796326794897"/>
      <geometry><cylinder radius="0.04" length="0.089159"/></geometry>
    </collision>
  </link>
  <joint name="link1_dh" type="fixed">
    <parent link="link1_rotor"/>
    <child link="link1"/>
    <origin xyz="0.0 0.0 0.089159" rpy="1.570796326794897 0.0 0.0"/>
  </joint>
  <link name="link1">
    <inertial>
      <origin xyz="0.0 -0.02561 0.00193" rpy="0 0 0"/>
      <mass value="3.7"/>
      <inertia ixx="0.0102675" ixy="0.0" ixz="0.0" iyy="0.00666" iyz="0.0" izz="0.0102675"/>
    </inertial>
  </link>
  <joint name="joint2" type="revolute">
    <parent link="link1"/>
    <child link="link2_rotor"/>
    <origin xyz="0.0 0.0 0.0" rpy="0.0 0.0 0.0"/>
    <axis xyz="0.0 0.0 1.0"/>
    <limit lower="-6.283185307179586" upper="6.283185307179586" effort="150.0" velocity="3.141592653589793"/>
  </joint>
  <link name="link2_rotor">
    <visual>
      <origin xyz="-0.2125 0.0 0.0" rpy="0.0 -1.570796326794897 0.0"/>
      <geometry><cylinder radius="0.04" length="0.425"/></geometry>
    </visual>
    <collision>
      <origin xyz="-0.2125 0.0 0.0" rpy="0.0 -1.570796326794897 0.0"/>
      <geometry><cylinder radius="0.04" length="0.425"/></geometry>
    </collision>
  </link>
  <joint name="link2_dh" type="fixed">
    <parent link="link2_rotor"/>
    <child link="link2"/>
    <origin xyz="-0.425 0.0 0.0" rpy="0.0 0.0 0.0"/>
  </joint>
  <link name="link2">
    <inertial>
      <origin xyz="0.2125 0.0 0.11336" rpy="0 0 0"/>
      <mass value="8.393"/>
      <inertia ixx="0.0151074" ixy="0.0" ixz="0.0" iyy="0.133885835416667" iyz="0.0" izz="0.133885835416667"/>
    </inertial>
  </link>
  <joint name="joint3" type="revolute">
    <parent link="link2"/>
    <child link="link3_rotor"/>
    <origin xyz="0.0 0.0 0.0" rpy="0.0 0.0 0.0"/>
    <axis xyz="0.0 0.0 1.0"/>
    <limit lower="-6.283185307179586" upper="6.283185307179586" effort="150.0" velocity="3.141592653589793"/>
  </joint>
  <link name="link3_rotor">
    <visual>
      <origin xyz="-0.196125 0.0 0.0" rpy="0.0 -1.570796326794897 0.0"/>
      <geometry><cylinder radius="0.04" length="0.39225"/></geometry>
    </visual>
    <collision>
      <origin xyz="-0.196125 0.0 0.0" rpy="0.0 -1.570796326794897 0.0"/>
      <geometry><cylinder radius="0.04" length="0.39225"/></geometry>
    </collision>
  </link>
  <joint name="link3_dh" type="fixed">
    <parent link="link3_rotor"/>
    <child link="link3"/>
    <origin xyz="-0.39225 0.0 0.0" rpy="0.0 0.0 0.0"/>
  </joint>
  <link name="link3">
    <inertial>
      <origin xyz="0.15 0.0 0.0265" rpy="0 0 0"/>
      <mass value="2.275"/>
      <inertia ixx="0.004095" ixy="0.0" ixz="0.0" iyy="0.031216803515625" iyz="0.0" izz="0.031216803515625"/>
    </inertial>
  </link>
  <joint name="joint4" type="revolute">
    <parent link="link3"/>
    <child link="link4_rotor"/>
    <origin xyz="0.0 0.0 0.0" rpy="0.0 0.0 0.0"/>
    <axis xyz="0.0 0.0 1.0"/>
    <limit lower="-6.283185307179586" upper="6.283185307179586" effort="28.0" velocity="3.141592653589793"/>
  </joint>
  <link name="link4_rotor">
    <visual>
      <origin xyz="0.0 0.0 0.054575" rpy="0.0 0.0 -1.570796326794897"/>
      <geometry><cylinder radius="0.04" length="0.10915"/></geometry>
    </visual>
    <collision>
      <origin xyz="0.0 0.0 0.054575" rpy="0.0 0.0 -1.570796326794897"/>
      <geometry><cylinder radius="0.04" length="0.10915"/></geometry>
    </collision>
  </link>
  <joint name="link4_dh" type="fixed">
    <parent link="link4_rotor"/>
    <child link="link4"/>
    <origin xyz="0.0 0.0 0.10915" rpy="1.570796326794897 0.0 0.0"/>
  </joint>
  <link name="link4">
    <inertial>
      <origin xyz="0.0 -0.0018 0.01634" rpy="0 0 0"/>
      <mass value="1.219"/>
      <inertia ixx="0.0025599" ixy="0.0" ixz="0.0" iyy="0.0021942" iyz="0.0" izz="0.0025599"/>
    </inertial>
  </link>
  <joint name="joint5" type="revolute">
    <parent link="link4"/>
    <child link="link5_rotor"/>
    <origin xyz="0.0 0.0 0.0" rpy="0.0 0.0 0.0"/>
    <axis xyz="0.0 0.0 1.0"/>
    <limit lower="-6.283185307179586" upper="6.283185307179586" effort="28.0" velocity="3.141592653589793"/>
  </joint>
  <link name="link5_rotor">
    <visual>
      <origin xyz="0.0 0.0 0.047325" rpy="0.0 0.0 -1.570796326794897"/>
      <geometry><cylinder radius="0.04" length="0.09465"/></geometry>
    </visual>
    <collision>
      <origin xyz="0.0 0.0 0.047325" rpy="0.0 0.0 -1.570796326794897"/>
      <geometry><cylinder radius="0.04" length="0.09465"/></geometry>
    </collision>
  </link>
  <joint name="link5_dh" type="fixed">
    <parent link="link5_rotor"/>
    <child link="link5"/>
    <origin xyz="0.0 0.0 0.09465" rpy="-1.570796326794897 0.0 0.0"/>
  </joint>
  <link name="link5">
    <inertial>
      <origin xyz="0.0 0.0018 0.01634" rpy="0 0 0"/>
      <mass value="1.219"/>
      <inertia ixx="0.0025599" ixy="0.0" ixz="0.0" iyy="0.0021942" iyz="0.0" izz="0.0025599"/>
    </inertial>
  </link>
  <joint name="joint6" type="revolute">
    <parent link="link5"/>
    <child link="link6_rotor"/>
    <origin xyz="0.0 0.0 0.0" rpy="0.0 0.0 0.0"/>
    <axis xyz="0.0 0.0 1.0"/>
    <limit lower="-6.283185307179586" upper="6.283185307179586" effort="28.0" velocity="3.141592653589793"/>
  </joint>
  <link name="link6_rotor">
    <visual>
      <origin xyz="0.0 0.0 0.04115" rpy="0.0 0.0 -1.570796326794897"/>
      <geometry><cylinder radius="0.04" length="0.0823"/></geometry>
    </visual>
    <collision>
      <origin xyz="0.0 0.0 0.04115" rpy="0.0 0.0 -1.570796326794897"/>
      <geometry><cylinder radius="0.04" length="0.0823"/></geometry>
    </collision>
  </link>
  <joint name="link6_dh" type="fixed">
    <parent link="link6_rotor"/>
    <child link="link6"/>
    <origin xyz="0.0 0.0 0.0823" rpy="0.0 0.0 0.0"/>
  </joint>
  <link name="link6">
    <inertial>
      <origin xyz="0.0 0.0 -0.001159" rpy="0 0 0"/>
      <mass value="0.1879"/>
      <inertia ixx="8.4695925e-05" ixy="0.0" ixz="0.0" iyy="8.4695925e-05" iyz="0.0" izz="0.0001321171875"/>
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
