<?xml version="1.0"?>
<!--
  Two UR5e-class 6-joint arms on a common stand, each with a Robotiq-2F-85-like parallel gripper, for kumitate.

  Written for kumitate from published figures; no upstream file text is copied.
  Kinematics: Universal Robots' published DH table for the UR5e ("DH parameters for calculations of kinematics
  and dynamics", Universal Robots support article): d1 0.1625, a2 -0.425, a3 -0.3922, d4 0.1333, d5 0.0997,
  d6 0.0996 m; alpha pi/2, 0, 0, pi/2, -pi/2, 0; the other a and d are 0. Each joint's origin below is the
  previous DH row, Tz(d) Tx(a) Rx(alpha), and every joint turns about its own z, so the joint values are UR's
  (zero = the arm stretched out horizontally, as on the controller). The link masses are from the same article.
  Joint ranges (+-360 deg for all six joints) and speeds (180 deg/s for all six joints): UR5e technical
  specifications (datasheet). The gripper follows robots/gripper/robotiq_2f85.toml, mounted as in
  robots/nextage/nextage.urdf (hand body frame on the flange, TCP 130 mm out, two prismatic fingers).

  Frames: x towards the table, y left, z up.
    base_link  the stand, fixed to the world. Its origin lies ON THE TABLE-TOP PLANE, at the middle of the stand's
               front edge: kumitate's world = this frame, so the table top is z = 0 (the workspace kumitate assumes
               for a robot.toml without [workspace]: a 0.8 x 1.2 m table centred at x = 0.45, the assembly at
               (0.45, 0, 0)). The floor is 0.80 m below.
    left_base_link, right_base_link  UR's base frames (DH frame 0), on the stand top at (-0.1, +-0.32, 0), turned
               by pi about z so that each arm's zero pose points at the table.

  Collision geometry: primitives only (cylinders, boxes), sized from the DH offsets and plausible housing radii
  (UR5e housings are about 0.09 to 0.15 m across). They are ESTIMATES, not measured from UR's CAD. Each shape
  stops short of the next joint, so that links that are not parent and child do not overlap in the home pose.
  <visual> repeats the collision shapes.

  Inertials: the masses as cited; the inertia tensors are ESTIMATES (a uniform solid cylinder of the link's mass).
  Effort: 150 N m (joints 1-3) and 28 N m (joints 4-6), the rated torques of UR5e's size 3 and size 1 joints
  (kumitate does not use them).
-->
<robot name="ur5e_cell">
  <!-- For MuJoCo (mj_loadXML of this URDF): keep the links hung on fixed joints (the TCPs) as bodies. -->
  <mujoco>
    <compiler discardvisual="true" fusestatic="false"/>
  </mujoco>

  <material name="grey"><color rgba="0.75 0.78 0.8 1"/></material>
  <material name="dark"><color rgba="0.3 0.3 0.3 1"/></material>
  <material name="blue"><color rgba="0.25 0.4 0.8 1"/></material>
  <material name="stand"><color rgba="0.55 0.55 0.6 1"/></material>

  <!-- The stand: a box x -0.30..0, y +-0.55, z -0.80..0 (the floor to the table-top plane; ESTIMATE of a plain steel
       stand). Its front face is 0.05 m behind the table's near edge (x = 0.05). -->
  <link name="base_link">
    <!-- mass ESTIMATE (fixed to the world, so it does not matter) -->
    <inertial>
      <origin xyz="-0.15 0 -0.4" rpy="0 0 0"/>
      <mass value="60.0"/>
      <inertia ixx="4.55" ixy="0" ixz="0" iyy="4.55" iyz="0" izz="2.7"/>
    </inertial>
    <visual>
      <origin xyz="-0.15 0 -0.4" rpy="0 0 0"/>
      <geometry><box size="0.3 1.1 0.8"/></geometry>
      <material name="stand"/>
    </visual>
    <collision>
      <origin xyz="-0.15 0 -0.4" rpy="0 0 0"/>
      <geometry><box size="0.3 1.1 0.8"/></geometry>
    </collision>
  </link>

  <!-- ================================ left arm ================================ -->

  <!-- The left arm's base on the stand top at (-0.1, +0.32, 0). Yaw pi: UR's base frame (the DH frame 0) has the arm
       stretched along its -x at zero joint angles; turned, the left arm's zero pose points at the table (+x). -->
  <joint name="left_base_mount" type="fixed">
    <parent link="base_link"/>
    <child link="left_base_link"/>
    <origin xyz="-0.1 0.32 0" rpy="0 0 3.14159265"/>
  </joint>
  <!-- Base housing: cylinder r 0.075, 0.09 high (ESTIMATE). -->
  <link name="left_base_link">
    <!-- mass 4.0 kg: ESTIMATE (UR5e 20.6 kg in all, datasheet, less the six moving links below) -->
    <inertial>
      <origin xyz="0 0 0.045" rpy="0 0 0"/>
      <mass value="4.0"/>
      <inertia ixx="0.008325" ixy="0" ixz="0" iyy="0.008325" iyz="0" izz="0.01125"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.045" rpy="0 0 0"/>
      <geometry><cylinder radius="0.075" length="0.09"/></geometry>
      <material name="grey"/>
    </visual>
    <collision>
      <origin xyz="0 0 0.045" rpy="0 0 0"/>
      <geometry><cylinder radius="0.075" length="0.09"/></geometry>
    </collision>
  </link>
  <!-- Joint 1, shoulder pan (base). Axis z of the DH frame 0. Range +-360 deg, speed 180 deg/s: UR5e technical specifications. -->
  <joint name="left_shoulder_pan_joint" type="revolute">
    <parent link="left_base_link"/>
    <child link="left_shoulder_link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.28318531" upper="6.28318531" velocity="3.14159265" effort="150"/>
  </joint>
  <!-- Shoulder housing above the base: cylinder r 0.068 along z, z 0.092..0.22 (ESTIMATE). -->
  <link name="left_shoulder_link">
    <!-- mass 3.761 kg: UR, DH parameters for calculations of kinematics and dynamics (UR5e) -->
    <inertial>
      <origin xyz="0 0 0.156" rpy="0 0 0"/>
      <mass value="3.761"/>
      <inertia ixx="0.00948273" ixy="0" ixz="0" iyy="0.00948273" iyz="0" izz="0.00869543"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.156" rpy="0 0 0"/>
      <geometry><cylinder radius="0.068" length="0.128"/></geometry>
      <material name="grey"/>
    </visual>
    <collision>
      <origin xyz="0 0 0.156" rpy="0 0 0"/>
      <geometry><cylinder radius="0.068" length="0.128"/></geometry>
    </collision>
  </link>
  <!-- Joint 2, shoulder lift. Origin = DH row 1: d1 = 0.1625, a1 = 0, alpha1 = pi/2 (Tz(d1) Rx(alpha1)). Range +-360 deg, 180 deg/s. -->
  <joint name="left_shoulder_lift_joint" type="revolute">
    <parent link="left_shoulder_link"/>
    <child link="left_upper_arm_link"/>
    <origin xyz="0 0 0.1625" rpy="1.57079633 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.28318531" upper="6.28318531" velocity="3.14159265" effort="150"/>
  </joint>
  <!-- Upper arm: the shoulder-lift motor housing along the joint axis (cylinder r 0.068, z 0.03..0.19) and the tube
       from shoulder to elbow (cylinder r 0.054 along -x, x -0.075..-0.35, 0.135 m out along the joint axis, where UR
       arms carry it). ESTIMATES. -->
  <link name="left_upper_arm_link">
    <!-- mass 8.058 kg: UR, DH parameters for calculations of kinematics and dynamics (UR5e) -->
    <inertial>
      <origin xyz="-0.2125 0 0.135" rpy="0 0 0"/>
      <mass value="8.058"/>
      <inertia ixx="0.0117486" ixy="0" ixz="0" iyy="0.127164" iyz="0" izz="0.127164"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.11" rpy="0 0 0"/>
      <geometry><cylinder radius="0.068" length="0.16"/></geometry>
      <material name="grey"/>
    </visual>
    <collision>
      <origin xyz="0 0 0.11" rpy="0 0 0"/>
      <geometry><cylinder radius="0.068" length="0.16"/></geometry>
    </collision>
    <visual>
      <origin xyz="-0.2125 0 0.135" rpy="0 1.57079633 0"/>
      <geometry><cylinder radius="0.054" length="0.275"/></geometry>
      <material name="grey"/>
    </visual>
    <collision>
      <origin xyz="-0.2125 0 0.135" rpy="0 1.57079633 0"/>
      <geometry><cylinder radius="0.054" length="0.275"/></geometry>
    </collision>
  </link>
  <!-- Joint 3, elbow. Origin = DH row 2: a2 = -0.425 (Tx(a2)), alpha2 = 0. Range +-360 deg, 180 deg/s. -->
  <joint name="left_elbow_joint" type="revolute">
    <parent link="left_upper_arm_link"/>
    <child link="left_forearm_link"/>
    <origin xyz="-0.425 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.28318531" upper="6.28318531" velocity="3.14159265" effort="150"/>
  </joint>
  <!-- Forearm: the elbow housing along the joint axis (cylinder r 0.058, z 0..0.18) and the tube from elbow to
       wrist (cylinder r 0.045 along -x, x -0.065..-0.33, 0.01 m out along the joint axis). ESTIMATES. -->
  <link name="left_forearm_link">
    <!-- mass 2.846 kg: UR, DH parameters for calculations of kinematics and dynamics (UR5e) -->
    <inertial>
      <origin xyz="-0.196 0 0.01" rpy="0 0 0"/>
      <mass value="2.846"/>
      <inertia ixx="0.00288157" ixy="0" ixz="0" iyy="0.037922" iyz="0" izz="0.037922"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.09" rpy="0 0 0"/>
      <geometry><cylinder radius="0.058" length="0.18"/></geometry>
      <material name="grey"/>
    </visual>
    <collision>
      <origin xyz="0 0 0.09" rpy="0 0 0"/>
      <geometry><cylinder radius="0.058" length="0.18"/></geometry>
    </collision>
    <visual>
      <origin xyz="-0.1975 0 0.01" rpy="0 1.57079633 0"/>
      <geometry><cylinder radius="0.045" length="0.265"/></geometry>
      <material name="grey"/>
    </visual>
    <collision>
      <origin xyz="-0.1975 0 0.01" rpy="0 1.57079633 0"/>
      <geometry><cylinder radius="0.045" length="0.265"/></geometry>
    </collision>
  </link>
  <!-- Joint 4, wrist 1. Origin = DH row 3: a3 = -0.3922 (Tx(a3)), alpha3 = 0. Range +-360 deg, 180 deg/s. -->
  <joint name="left_wrist_1_joint" type="revolute">
    <parent link="left_forearm_link"/>
    <child link="left_wrist_1_link"/>
    <origin xyz="-0.3922 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.28318531" upper="6.28318531" velocity="3.14159265" effort="28"/>
  </joint>
  <!-- Wrist 1 housing along its axis: cylinder r 0.045, z -0.03..0.09 (ESTIMATE). -->
  <link name="left_wrist_1_link">
    <!-- mass 1.37 kg: UR, DH parameters for calculations of kinematics and dynamics (UR5e) -->
    <inertial>
      <origin xyz="0 0 0.03" rpy="0 0 0"/>
      <mass value="1.37"/>
      <inertia ixx="0.00233756" ixy="0" ixz="0" iyy="0.00233756" iyz="0" izz="0.00138713"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.03" rpy="0 0 0"/>
      <geometry><cylinder radius="0.045" length="0.12"/></geometry>
      <material name="grey"/>
    </visual>
    <collision>
      <origin xyz="0 0 0.03" rpy="0 0 0"/>
      <geometry><cylinder radius="0.045" length="0.12"/></geometry>
    </collision>
  </link>
  <!-- Joint 5, wrist 2. Origin = DH row 4: d4 = 0.1333, a4 = 0, alpha4 = pi/2 (Tz(d4) Rx(alpha4)). Range +-360 deg, 180 deg/s. -->
  <joint name="left_wrist_2_joint" type="revolute">
    <parent link="left_wrist_1_link"/>
    <child link="left_wrist_2_link"/>
    <origin xyz="0 0 0.1333" rpy="1.57079633 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.28318531" upper="6.28318531" velocity="3.14159265" effort="28"/>
  </joint>
  <!-- Wrist 2 housing along its axis: cylinder r 0.045, z -0.05..0.055 (ESTIMATE). -->
  <link name="left_wrist_2_link">
    <!-- mass 1.3 kg: UR, DH parameters for calculations of kinematics and dynamics (UR5e) -->
    <inertial>
      <origin xyz="0 0 0.0025" rpy="0 0 0"/>
      <mass value="1.3"/>
      <inertia ixx="0.0018525" ixy="0" ixz="0" iyy="0.0018525" iyz="0" izz="0.00131625"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.0025" rpy="0 0 0"/>
      <geometry><cylinder radius="0.045" length="0.105"/></geometry>
      <material name="grey"/>
    </visual>
    <collision>
      <origin xyz="0 0 0.0025" rpy="0 0 0"/>
      <geometry><cylinder radius="0.045" length="0.105"/></geometry>
    </collision>
  </link>
  <!-- Joint 6, wrist 3. Origin = DH row 5: d5 = 0.0997, a5 = 0, alpha5 = -pi/2 (Tz(d5) Rx(alpha5)). Range +-360 deg, 180 deg/s. -->
  <joint name="left_wrist_3_joint" type="revolute">
    <parent link="left_wrist_2_link"/>
    <child link="left_wrist_3_link"/>
    <origin xyz="0 0 0.0997" rpy="-1.57079633 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.28318531" upper="6.28318531" velocity="3.14159265" effort="28"/>
  </joint>
  <!-- Wrist 3 housing up to the flange: cylinder r 0.04 along the tool axis, z 0..0.095 (ESTIMATE). -->
  <link name="left_wrist_3_link">
    <!-- mass 0.365 kg: UR, DH parameters for calculations of kinematics and dynamics (UR5e) -->
    <inertial>
      <origin xyz="0 0 0.0475" rpy="0 0 0"/>
      <mass value="0.365"/>
      <inertia ixx="0.00042051" ixy="0" ixz="0" iyy="0.00042051" iyz="0" izz="0.000292"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.0475" rpy="0 0 0"/>
      <geometry><cylinder radius="0.04" length="0.095"/></geometry>
      <material name="grey"/>
    </visual>
    <collision>
      <origin xyz="0 0 0.0475" rpy="0 0 0"/>
      <geometry><cylinder radius="0.04" length="0.095"/></geometry>
    </collision>
  </link>

  <!-- Tool flange = gripper mounting face: DH row 6, d6 = 0.0996 along the tool axis (alpha6 = 0). The hand frame:
       +z the approach axis (out of the flange), +y the closing axis, origin on the flange face. -->
  <joint name="left_gripper_mount" type="fixed">
    <parent link="left_wrist_3_link"/>
    <child link="left_gripper_base"/>
    <origin xyz="0 0 0.0996" rpy="0 0 0"/>
  </joint>
  <!-- Gripper body (palm box 75 x 92 x 55 mm from robots/gripper/robotiq_2f85.toml, from the flange face to 55 mm out). -->
  <link name="left_gripper_base">
    <!-- mass 0.785 kg: 2F-85 925 g (manual) less 0.07 kg per finger (ESTIMATE of the split) -->
    <inertial>
      <origin xyz="0 0 0.0275" rpy="0 0 0"/>
      <mass value="0.785"/>
      <inertia ixx="0.000595292" ixy="0" ixz="0" iyy="0.000595292" iyz="0" izz="0.000794813"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.0275" rpy="0 0 0"/>
      <geometry><box size="0.075 0.092 0.055"/></geometry>
      <material name="dark"/>
    </visual>
    <collision>
      <origin xyz="0 0 0.0275" rpy="0 0 0"/>
      <geometry><box size="0.075 0.092 0.055"/></geometry>
    </collision>
  </link>
  <!-- TCP: flange_to_tcp = 130 mm along the approach axis (robots/gripper/robotiq_2f85.toml); the axes of the hand
       frame: +z approach, +y closing axis, origin between the pads. -->
  <joint name="left_tcp_joint" type="fixed">
    <parent link="left_gripper_base"/>
    <child link="left_tcp"/>
    <origin xyz="0 0 0.13" rpy="0 0 0"/>
  </joint>
  <!-- TCP frame (no geometry). -->
  <link name="left_tcp">
    <!-- placeholder mass (1 g) so that every link has an inertial -->
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.001"/>
      <inertia ixx="1e-08" ixy="0" ixz="0" iyy="1e-08" iyz="0" izz="1e-08"/>
    </inertial>
  </link>
  <!-- Finger on the +y side of the TCP frame (joint frame = TCP frame). q = 0: FULLY OPEN (pad inner face at y = +42.5 mm);
       q = 0.0425 m (half the 85 mm stroke): fully closed, the pads meet at y = 0. Axis 0 -1 0 so that +q closes.
       0.15 m/s: the 2F-85's 150 mm/s maximum closing speed (Robotiq 2F-85 manual). -->
  <joint name="left_finger_1_joint" type="prismatic">
    <parent link="left_gripper_base"/>
    <child link="left_finger_1"/>
    <origin xyz="0 0 0.13" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="0" upper="0.0425" velocity="0.15" effort="100"/>
  </joint>
  <!-- Finger linkage box (22 x 12 x 56 mm) and pad box (22 x 6.35 x 37.5 mm), from robots/gripper/robotiq_2f85.toml,
       in the TCP frame, fingers fully open. -->
  <link name="left_finger_1">
    <!-- mass 0.07 kg: ESTIMATE -->
    <inertial>
      <origin xyz="0 0.051 -0.04675" rpy="0 0 0"/>
      <mass value="0.07"/>
      <inertia ixx="2.04108e-05" ixy="0" ixz="0" iyy="2.04108e-05" iyz="0" izz="4.235e-06"/>
    </inertial>
    <visual>
      <origin xyz="0 0.051 -0.04675" rpy="0 0 0"/>
      <geometry><box size="0.022 0.012 0.056"/></geometry>
      <material name="blue"/>
    </visual>
    <collision>
      <origin xyz="0 0.051 -0.04675" rpy="0 0 0"/>
      <geometry><box size="0.022 0.012 0.056"/></geometry>
    </collision>
    <visual>
      <origin xyz="0 0.045675 0" rpy="0 0 0"/>
      <geometry><box size="0.022 0.00635 0.0375"/></geometry>
      <material name="blue"/>
    </visual>
    <collision>
      <origin xyz="0 0.045675 0" rpy="0 0 0"/>
      <geometry><box size="0.022 0.00635 0.0375"/></geometry>
    </collision>
  </link>
  <!-- Finger on the -y side of the TCP frame (joint frame = TCP frame). q = 0: FULLY OPEN (pad inner face at y = -42.5 mm);
       q = 0.0425 m (half the 85 mm stroke): fully closed, the pads meet at y = 0. Axis 0 1 0 so that +q closes.
       0.15 m/s: the 2F-85's 150 mm/s maximum closing speed (Robotiq 2F-85 manual). -->
  <joint name="left_finger_2_joint" type="prismatic">
    <parent link="left_gripper_base"/>
    <child link="left_finger_2"/>
    <origin xyz="0 0 0.13" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="0" upper="0.0425" velocity="0.15" effort="100"/>
  </joint>
  <!-- Finger linkage box (22 x 12 x 56 mm) and pad box (22 x 6.35 x 37.5 mm), from robots/gripper/robotiq_2f85.toml,
       in the TCP frame, fingers fully open. -->
  <link name="left_finger_2">
    <!-- mass 0.07 kg: ESTIMATE -->
    <inertial>
      <origin xyz="0 -0.051 -0.04675" rpy="0 0 0"/>
      <mass value="0.07"/>
      <inertia ixx="2.04108e-05" ixy="0" ixz="0" iyy="2.04108e-05" iyz="0" izz="4.235e-06"/>
    </inertial>
    <visual>
      <origin xyz="0 -0.051 -0.04675" rpy="0 0 0"/>
      <geometry><box size="0.022 0.012 0.056"/></geometry>
      <material name="blue"/>
    </visual>
    <collision>
      <origin xyz="0 -0.051 -0.04675" rpy="0 0 0"/>
      <geometry><box size="0.022 0.012 0.056"/></geometry>
    </collision>
    <visual>
      <origin xyz="0 -0.045675 0" rpy="0 0 0"/>
      <geometry><box size="0.022 0.00635 0.0375"/></geometry>
      <material name="blue"/>
    </visual>
    <collision>
      <origin xyz="0 -0.045675 0" rpy="0 0 0"/>
      <geometry><box size="0.022 0.00635 0.0375"/></geometry>
    </collision>
  </link>

  <!-- ================================ right arm ================================ -->

  <!-- The right arm's base on the stand top at (-0.1, -0.32, 0). Yaw pi: UR's base frame (the DH frame 0) has the arm
       stretched along its -x at zero joint angles; turned, the right arm's zero pose points at the table (+x). -->
  <joint name="right_base_mount" type="fixed">
    <parent link="base_link"/>
    <child link="right_base_link"/>
    <origin xyz="-0.1 -0.32 0" rpy="0 0 3.14159265"/>
  </joint>
  <!-- Base housing: cylinder r 0.075, 0.09 high (ESTIMATE). -->
  <link name="right_base_link">
    <!-- mass 4.0 kg: ESTIMATE (UR5e 20.6 kg in all, datasheet, less the six moving links below) -->
    <inertial>
      <origin xyz="0 0 0.045" rpy="0 0 0"/>
      <mass value="4.0"/>
      <inertia ixx="0.008325" ixy="0" ixz="0" iyy="0.008325" iyz="0" izz="0.01125"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.045" rpy="0 0 0"/>
      <geometry><cylinder radius="0.075" length="0.09"/></geometry>
      <material name="grey"/>
    </visual>
    <collision>
      <origin xyz="0 0 0.045" rpy="0 0 0"/>
      <geometry><cylinder radius="0.075" length="0.09"/></geometry>
    </collision>
  </link>
  <!-- Joint 1, shoulder pan (base). Axis z of the DH frame 0. Range +-360 deg, speed 180 deg/s: UR5e technical specifications. -->
  <joint name="right_shoulder_pan_joint" type="revolute">
    <parent link="right_base_link"/>
    <child link="right_shoulder_link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.28318531" upper="6.28318531" velocity="3.14159265" effort="150"/>
  </joint>
  <!-- Shoulder housing above the base: cylinder r 0.068 along z, z 0.092..0.22 (ESTIMATE). -->
  <link name="right_shoulder_link">
    <!-- mass 3.761 kg: UR, DH parameters for calculations of kinematics and dynamics (UR5e) -->
    <inertial>
      <origin xyz="0 0 0.156" rpy="0 0 0"/>
      <mass value="3.761"/>
      <inertia ixx="0.00948273" ixy="0" ixz="0" iyy="0.00948273" iyz="0" izz="0.00869543"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.156" rpy="0 0 0"/>
      <geometry><cylinder radius="0.068" length="0.128"/></geometry>
      <material name="grey"/>
    </visual>
    <collision>
      <origin xyz="0 0 0.156" rpy="0 0 0"/>
      <geometry><cylinder radius="0.068" length="0.128"/></geometry>
    </collision>
  </link>
  <!-- Joint 2, shoulder lift. Origin = DH row 1: d1 = 0.1625, a1 = 0, alpha1 = pi/2 (Tz(d1) Rx(alpha1)). Range +-360 deg, 180 deg/s. -->
  <joint name="right_shoulder_lift_joint" type="revolute">
    <parent link="right_shoulder_link"/>
    <child link="right_upper_arm_link"/>
    <origin xyz="0 0 0.1625" rpy="1.57079633 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.28318531" upper="6.28318531" velocity="3.14159265" effort="150"/>
  </joint>
  <!-- Upper arm: the shoulder-lift motor housing along the joint axis (cylinder r 0.068, z 0.03..0.19) and the tube
       from shoulder to elbow (cylinder r 0.054 along -x, x -0.075..-0.35, 0.135 m out along the joint axis, where UR
       arms carry it). ESTIMATES. -->
  <link name="right_upper_arm_link">
    <!-- mass 8.058 kg: UR, DH parameters for calculations of kinematics and dynamics (UR5e) -->
    <inertial>
      <origin xyz="-0.2125 0 0.135" rpy="0 0 0"/>
      <mass value="8.058"/>
      <inertia ixx="0.0117486" ixy="0" ixz="0" iyy="0.127164" iyz="0" izz="0.127164"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.11" rpy="0 0 0"/>
      <geometry><cylinder radius="0.068" length="0.16"/></geometry>
      <material name="grey"/>
    </visual>
    <collision>
      <origin xyz="0 0 0.11" rpy="0 0 0"/>
      <geometry><cylinder radius="0.068" length="0.16"/></geometry>
    </collision>
    <visual>
      <origin xyz="-0.2125 0 0.135" rpy="0 1.57079633 0"/>
      <geometry><cylinder radius="0.054" length="0.275"/></geometry>
      <material name="grey"/>
    </visual>
    <collision>
      <origin xyz="-0.2125 0 0.135" rpy="0 1.57079633 0"/>
      <geometry><cylinder radius="0.054" length="0.275"/></geometry>
    </collision>
  </link>
  <!-- Joint 3, elbow. Origin = DH row 2: a2 = -0.425 (Tx(a2)), alpha2 = 0. Range +-360 deg, 180 deg/s. -->
  <joint name="right_elbow_joint" type="revolute">
    <parent link="right_upper_arm_link"/>
    <child link="right_forearm_link"/>
    <origin xyz="-0.425 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.28318531" upper="6.28318531" velocity="3.14159265" effort="150"/>
  </joint>
  <!-- Forearm: the elbow housing along the joint axis (cylinder r 0.058, z 0..0.18) and the tube from elbow to
       wrist (cylinder r 0.045 along -x, x -0.065..-0.33, 0.01 m out along the joint axis). ESTIMATES. -->
  <link name="right_forearm_link">
    <!-- mass 2.846 kg: UR, DH parameters for calculations of kinematics and dynamics (UR5e) -->
    <inertial>
      <origin xyz="-0.196 0 0.01" rpy="0 0 0"/>
      <mass value="2.846"/>
      <inertia ixx="0.00288157" ixy="0" ixz="0" iyy="0.037922" iyz="0" izz="0.037922"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.09" rpy="0 0 0"/>
      <geometry><cylinder radius="0.058" length="0.18"/></geometry>
      <material name="grey"/>
    </visual>
    <collision>
      <origin xyz="0 0 0.09" rpy="0 0 0"/>
      <geometry><cylinder radius="0.058" length="0.18"/></geometry>
    </collision>
    <visual>
      <origin xyz="-0.1975 0 0.01" rpy="0 1.57079633 0"/>
      <geometry><cylinder radius="0.045" length="0.265"/></geometry>
      <material name="grey"/>
    </visual>
    <collision>
      <origin xyz="-0.1975 0 0.01" rpy="0 1.57079633 0"/>
      <geometry><cylinder radius="0.045" length="0.265"/></geometry>
    </collision>
  </link>
  <!-- Joint 4, wrist 1. Origin = DH row 3: a3 = -0.3922 (Tx(a3)), alpha3 = 0. Range +-360 deg, 180 deg/s. -->
  <joint name="right_wrist_1_joint" type="revolute">
    <parent link="right_forearm_link"/>
    <child link="right_wrist_1_link"/>
    <origin xyz="-0.3922 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.28318531" upper="6.28318531" velocity="3.14159265" effort="28"/>
  </joint>
  <!-- Wrist 1 housing along its axis: cylinder r 0.045, z -0.03..0.09 (ESTIMATE). -->
  <link name="right_wrist_1_link">
    <!-- mass 1.37 kg: UR, DH parameters for calculations of kinematics and dynamics (UR5e) -->
    <inertial>
      <origin xyz="0 0 0.03" rpy="0 0 0"/>
      <mass value="1.37"/>
      <inertia ixx="0.00233756" ixy="0" ixz="0" iyy="0.00233756" iyz="0" izz="0.00138713"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.03" rpy="0 0 0"/>
      <geometry><cylinder radius="0.045" length="0.12"/></geometry>
      <material name="grey"/>
    </visual>
    <collision>
      <origin xyz="0 0 0.03" rpy="0 0 0"/>
      <geometry><cylinder radius="0.045" length="0.12"/></geometry>
    </collision>
  </link>
  <!-- Joint 5, wrist 2. Origin = DH row 4: d4 = 0.1333, a4 = 0, alpha4 = pi/2 (Tz(d4) Rx(alpha4)). Range +-360 deg, 180 deg/s. -->
  <joint name="right_wrist_2_joint" type="revolute">
    <parent link="right_wrist_1_link"/>
    <child link="right_wrist_2_link"/>
    <origin xyz="0 0 0.1333" rpy="1.57079633 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.28318531" upper="6.28318531" velocity="3.14159265" effort="28"/>
  </joint>
  <!-- Wrist 2 housing along its axis: cylinder r 0.045, z -0.05..0.055 (ESTIMATE). -->
  <link name="right_wrist_2_link">
    <!-- mass 1.3 kg: UR, DH parameters for calculations of kinematics and dynamics (UR5e) -->
    <inertial>
      <origin xyz="0 0 0.0025" rpy="0 0 0"/>
      <mass value="1.3"/>
      <inertia ixx="0.0018525" ixy="0" ixz="0" iyy="0.0018525" iyz="0" izz="0.00131625"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.0025" rpy="0 0 0"/>
      <geometry><cylinder radius="0.045" length="0.105"/></geometry>
      <material name="grey"/>
    </visual>
    <collision>
      <origin xyz="0 0 0.0025" rpy="0 0 0"/>
      <geometry><cylinder radius="0.045" length="0.105"/></geometry>
    </collision>
  </link>
  <!-- Joint 6, wrist 3. Origin = DH row 5: d5 = 0.0997, a5 = 0, alpha5 = -pi/2 (Tz(d5) Rx(alpha5)). Range +-360 deg, 180 deg/s. -->
  <joint name="right_wrist_3_joint" type="revolute">
    <parent link="right_wrist_2_link"/>
    <child link="right_wrist_3_link"/>
    <origin xyz="0 0 0.0997" rpy="-1.57079633 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.28318531" upper="6.28318531" velocity="3.14159265" effort="28"/>
  </joint>
  <!-- Wrist 3 housing up to the flange: cylinder r 0.04 along the tool axis, z 0..0.095 (ESTIMATE). -->
  <link name="right_wrist_3_link">
    <!-- mass 0.365 kg: UR, DH parameters for calculations of kinematics and dynamics (UR5e) -->
    <inertial>
      <origin xyz="0 0 0.0475" rpy="0 0 0"/>
      <mass value="0.365"/>
      <inertia ixx="0.00042051" ixy="0" ixz="0" iyy="0.00042051" iyz="0" izz="0.000292"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.0475" rpy="0 0 0"/>
      <geometry><cylinder radius="0.04" length="0.095"/></geometry>
      <material name="grey"/>
    </visual>
    <collision>
      <origin xyz="0 0 0.0475" rpy="0 0 0"/>
      <geometry><cylinder radius="0.04" length="0.095"/></geometry>
    </collision>
  </link>

  <!-- Tool flange = gripper mounting face: DH row 6, d6 = 0.0996 along the tool axis (alpha6 = 0). The hand frame:
       +z the approach axis (out of the flange), +y the closing axis, origin on the flange face. -->
  <joint name="right_gripper_mount" type="fixed">
    <parent link="right_wrist_3_link"/>
    <child link="right_gripper_base"/>
    <origin xyz="0 0 0.0996" rpy="0 0 0"/>
  </joint>
  <!-- Gripper body (palm box 75 x 92 x 55 mm from robots/gripper/robotiq_2f85.toml, from the flange face to 55 mm out). -->
  <link name="right_gripper_base">
    <!-- mass 0.785 kg: 2F-85 925 g (manual) less 0.07 kg per finger (ESTIMATE of the split) -->
    <inertial>
      <origin xyz="0 0 0.0275" rpy="0 0 0"/>
      <mass value="0.785"/>
      <inertia ixx="0.000595292" ixy="0" ixz="0" iyy="0.000595292" iyz="0" izz="0.000794813"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.0275" rpy="0 0 0"/>
      <geometry><box size="0.075 0.092 0.055"/></geometry>
      <material name="dark"/>
    </visual>
    <collision>
      <origin xyz="0 0 0.0275" rpy="0 0 0"/>
      <geometry><box size="0.075 0.092 0.055"/></geometry>
    </collision>
  </link>
  <!-- TCP: flange_to_tcp = 130 mm along the approach axis (robots/gripper/robotiq_2f85.toml); the axes of the hand
       frame: +z approach, +y closing axis, origin between the pads. -->
  <joint name="right_tcp_joint" type="fixed">
    <parent link="right_gripper_base"/>
    <child link="right_tcp"/>
    <origin xyz="0 0 0.13" rpy="0 0 0"/>
  </joint>
  <!-- TCP frame (no geometry). -->
  <link name="right_tcp">
    <!-- placeholder mass (1 g) so that every link has an inertial -->
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0.001"/>
      <inertia ixx="1e-08" ixy="0" ixz="0" iyy="1e-08" iyz="0" izz="1e-08"/>
    </inertial>
  </link>
  <!-- Finger on the +y side of the TCP frame (joint frame = TCP frame). q = 0: FULLY OPEN (pad inner face at y = +42.5 mm);
       q = 0.0425 m (half the 85 mm stroke): fully closed, the pads meet at y = 0. Axis 0 -1 0 so that +q closes.
       0.15 m/s: the 2F-85's 150 mm/s maximum closing speed (Robotiq 2F-85 manual). -->
  <joint name="right_finger_1_joint" type="prismatic">
    <parent link="right_gripper_base"/>
    <child link="right_finger_1"/>
    <origin xyz="0 0 0.13" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="0" upper="0.0425" velocity="0.15" effort="100"/>
  </joint>
  <!-- Finger linkage box (22 x 12 x 56 mm) and pad box (22 x 6.35 x 37.5 mm), from robots/gripper/robotiq_2f85.toml,
       in the TCP frame, fingers fully open. -->
  <link name="right_finger_1">
    <!-- mass 0.07 kg: ESTIMATE -->
    <inertial>
      <origin xyz="0 0.051 -0.04675" rpy="0 0 0"/>
      <mass value="0.07"/>
      <inertia ixx="2.04108e-05" ixy="0" ixz="0" iyy="2.04108e-05" iyz="0" izz="4.235e-06"/>
    </inertial>
    <visual>
      <origin xyz="0 0.051 -0.04675" rpy="0 0 0"/>
      <geometry><box size="0.022 0.012 0.056"/></geometry>
      <material name="blue"/>
    </visual>
    <collision>
      <origin xyz="0 0.051 -0.04675" rpy="0 0 0"/>
      <geometry><box size="0.022 0.012 0.056"/></geometry>
    </collision>
    <visual>
      <origin xyz="0 0.045675 0" rpy="0 0 0"/>
      <geometry><box size="0.022 0.00635 0.0375"/></geometry>
      <material name="blue"/>
    </visual>
    <collision>
      <origin xyz="0 0.045675 0" rpy="0 0 0"/>
      <geometry><box size="0.022 0.00635 0.0375"/></geometry>
    </collision>
  </link>
  <!-- Finger on the -y side of the TCP frame (joint frame = TCP frame). q = 0: FULLY OPEN (pad inner face at y = -42.5 mm);
       q = 0.0425 m (half the 85 mm stroke): fully closed, the pads meet at y = 0. Axis 0 1 0 so that +q closes.
       0.15 m/s: the 2F-85's 150 mm/s maximum closing speed (Robotiq 2F-85 manual). -->
  <joint name="right_finger_2_joint" type="prismatic">
    <parent link="right_gripper_base"/>
    <child link="right_finger_2"/>
    <origin xyz="0 0 0.13" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="0" upper="0.0425" velocity="0.15" effort="100"/>
  </joint>
  <!-- Finger linkage box (22 x 12 x 56 mm) and pad box (22 x 6.35 x 37.5 mm), from robots/gripper/robotiq_2f85.toml,
       in the TCP frame, fingers fully open. -->
  <link name="right_finger_2">
    <!-- mass 0.07 kg: ESTIMATE -->
    <inertial>
      <origin xyz="0 -0.051 -0.04675" rpy="0 0 0"/>
      <mass value="0.07"/>
      <inertia ixx="2.04108e-05" ixy="0" ixz="0" iyy="2.04108e-05" iyz="0" izz="4.235e-06"/>
    </inertial>
    <visual>
      <origin xyz="0 -0.051 -0.04675" rpy="0 0 0"/>
      <geometry><box size="0.022 0.012 0.056"/></geometry>
      <material name="blue"/>
    </visual>
    <collision>
      <origin xyz="0 -0.051 -0.04675" rpy="0 0 0"/>
      <geometry><box size="0.022 0.012 0.056"/></geometry>
    </collision>
    <visual>
      <origin xyz="0 -0.045675 0" rpy="0 0 0"/>
      <geometry><box size="0.022 0.00635 0.0375"/></geometry>
      <material name="blue"/>
    </visual>
    <collision>
      <origin xyz="0 -0.045675 0" rpy="0 0 0"/>
      <geometry><box size="0.022 0.00635 0.0375"/></geometry>
    </collision>
  </link>
</robot>
