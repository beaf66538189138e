<?xml version="1.0" encoding="utf-8"?>
<!--
  Universal Robots UR5 (CB-series) 6-DoF arm.  Written for armkit from published numbers.

  DEFAULT END EFFECTOR: tool0
    (z axis out of the tool flange; tool0 coincides with UR's DH frame 6, the controller's
    tool flange frame with a zero TCP offset).  nq = 6.

  SOURCES
  * Kinematics: Universal Robots, "DH parameters for calculations of kinematics and
    dynamics" (support article), standard DH table for the UR5:
        joint   d_i (m)    a_i (m)    alpha_i (rad)
        1       0.089159   0          pi/2
        2       0         -0.425      0
        3       0         -0.39225    0
        4       0.10915    0          pi/2
        5       0.09465    0         -pi/2
        6       0.0823     0          0
  * Masses and centres of mass: the same UR article, dynamics table (UR5):
        m = (3.7, 8.393, 2.275, 1.219, 1.219, 0.1879) kg
        COM_i in DH frame i: (0, -0.02561, 0.00193), (0.2125, 0, 0.11336), (0.15, 0, 0.0265),
                             (0, -0.0018, 0.01634), (0, 0.0018, 0.01634), (0, 0, -0.001159)
    Below, each COM is the UR value converted into the URDF link frame (see LAYOUT).
  * Inertia tensors: NOT published by UR.  Each is a uniform solid cylinder approximation
    about the COM (I_axis = m r^2 / 2, I_perp = m (3 r^2 + h^2) / 12), dimensions given per link.
  * Base link inertial (4.0 kg cylinder r = 0.06, h = 0.05): the value used by ROS-Industrial's
    ur_description; the base never moves, so it does not enter the arm's dynamics.
  * Limits: position +-2 pi (all joints), velocity 3.15 rad/s (all joints), effort
    (150, 150, 150, 28, 28, 28) N m (UR5 technical specifications / ur_description).

  LAYOUT ("DH way", not the ROS-Industrial way): base_link is UR's DH base frame 0 (the
  controller's "Base" frame; ROS-Industrial's base_link is this frame rotated by pi about z).
  Link i's frame sits on joint axis i (z = joint axis), and joint i's origin is
  Tx(a_{i-1}) Rx(alpha_{i-1}) Tz(d_i) - the standard DH table re-grouped so that the joint
  rotation comes last, as URDF needs.  Hence standard DH frame i = link_i * Tx(a_i) Rx(alpha_i),
  and wrist_3_link = DH frame 6 (a6 = alpha6 = 0).  The zero configuration is UR's:
  at q = 0, tool0 is at (a2 + a3, -(d4 + d6), d1 - d5) = (-0.81725, -0.19145, -0.005491)
  in base_link, with its z axis along -y.
  flange follows the ROS-Industrial REP-199 convention (x axis out of the flange);
  tool0 has z out of the flange; both sit at the same point.
-->
<robot name="ur5">

  <!-- DH base frame. Inertial: ROS-I ur_description's base (4.0 kg cylinder r 0.06 h 0.05). -->
  <link name="base_link">
    <inertial>
      <origin xyz="0 0 0.025" rpy="0 0 0"/>
      <mass value="4.0"/>
      <inertia ixx="0.00443333" ixy="0" ixz="0" iyy="0.00443333" iyz="0" izz="0.0072"/>
    </inertial>
  </link>

  <!-- Joint 1: Tz(d1), d1 = 0.089159 -->
  <joint name="shoulder_pan_joint" type="revolute">
    <parent link="base_link"/>
    <child link="shoulder_link"/>
    <origin xyz="0 0 0.089159" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.283185307179586" upper="6.283185307179586" effort="150" velocity="3.15"/>
  </joint>

  <!-- m = 3.7 (UR). COM: UR (0, -0.02561, 0.00193) in DH frame 1 = Rx(pi/2) of this frame.
       Inertia: cylinder r = 0.06, h = 0.15 along this z axis (joint-1 axis). -->
  <link name="shoulder_link">
    <inertial>
      <origin xyz="0 -0.00193 -0.02561" rpy="0 0 0"/>
      <mass value="3.7"/>
      <inertia ixx="0.0102675" ixy="0" ixz="0" iyy="0.0102675" iyz="0" izz="0.00666"/>
    </inertial>
  </link>

  <!-- Joint 2: Tx(a1) Rx(alpha1) Tz(d2) = Rx(pi/2) -->
  <joint name="shoulder_lift_joint" type="revolute">
    <parent link="shoulder_link"/>
    <child link="upper_arm_link"/>
    <origin xyz="0 0 0" rpy="1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.283185307179586" upper="6.283185307179586" effort="150" velocity="3.15"/>
  </joint>

  <!-- m = 8.393 (UR). COM: UR (0.2125, 0, 0.11336) in DH frame 2 = Tx(-0.425) of this frame.
       Inertia: cylinder r = 0.06, h = 0.425 along this x axis (the upper arm). -->
  <link name="upper_arm_link">
    <inertial>
      <origin xyz="-0.2125 0 0.11336" rpy="0 0 0"/>
      <mass value="8.393"/>
      <inertia ixx="0.0151074" ixy="0" ixz="0" iyy="0.133886" iyz="0" izz="0.133886"/>
    </inertial>
  </link>

  <!-- Joint 3: Tx(a2) = Tx(-0.425) -->
  <joint name="elbow_joint" type="revolute">
    <parent link="upper_arm_link"/>
    <child link="forearm_link"/>
    <origin xyz="-0.425 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.283185307179586" upper="6.283185307179586" effort="150" velocity="3.15"/>
  </joint>

  <!-- m = 2.275 (UR). COM: UR (0.15, 0, 0.0265) in DH frame 3 = Tx(-0.39225) of this frame.
       Inertia: cylinder r = 0.05, h = 0.39225 along this x axis (the forearm). -->
  <link name="forearm_link">
    <inertial>
      <origin xyz="-0.24225 0 0.0265" rpy="0 0 0"/>
      <mass value="2.275"/>
      <inertia ixx="0.00284375" ixy="0" ixz="0" iyy="0.0305912" iyz="0" izz="0.0305912"/>
    </inertial>
  </link>

  <!-- Joint 4: Tx(a3) Tz(d4) = Tx(-0.39225) Tz(0.10915) -->
  <joint name="wrist_1_joint" type="revolute">
    <parent link="forearm_link"/>
    <child link="wrist_1_link"/>
    <origin xyz="-0.39225 0 0.10915" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.283185307179586" upper="6.283185307179586" effort="28" velocity="3.15"/>
  </joint>

  <!-- m = 1.219 (UR). COM: UR (0, -0.0018, 0.01634) in DH frame 4 = Rx(pi/2) of this frame.
       Inertia: cylinder r = 0.045, h = 0.12 along this z axis (joint-4 axis). -->
  <link name="wrist_1_link">
    <inertial>
      <origin xyz="0 -0.01634 -0.0018" rpy="0 0 0"/>
      <mass value="1.219"/>
      <inertia ixx="0.00207992" ixy="0" ixz="0" iyy="0.00207992" iyz="0" izz="0.00123424"/>
    </inertial>
  </link>

  <!-- Joint 5: Rx(alpha4) Tz(d5) = Rx(pi/2) Tz(0.09465)  ->  xyz = (0, -0.09465, 0) -->
  <joint name="wrist_2_joint" type="revolute">
    <parent link="wrist_1_link"/>
    <child link="wrist_2_link"/>
    <origin xyz="0 -0.09465 0" rpy="1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.283185307179586" upper="6.283185307179586" effort="28" velocity="3.15"/>
  </joint>

  <!-- m = 1.219 (UR). COM: UR (0, 0.0018, 0.01634) in DH frame 5 = Rx(-pi/2) of this frame.
       Inertia: cylinder r = 0.045, h = 0.12 along this z axis (joint-5 axis). -->
  <link name="wrist_2_link">
    <inertial>
      <origin xyz="0 0.01634 -0.0018" rpy="0 0 0"/>
      <mass value="1.219"/>
      <inertia ixx="0.00207992" ixy="0" ixz="0" iyy="0.00207992" iyz="0" izz="0.00123424"/>
    </inertial>
  </link>

  <!-- Joint 6: Rx(alpha5) Tz(d6) = Rx(-pi/2) Tz(0.0823)  ->  xyz = (0, 0.0823, 0) -->
  <joint name="wrist_3_joint" type="revolute">
    <parent link="wrist_2_link"/>
    <child link="wrist_3_link"/>
    <origin xyz="0 0.0823 0" rpy="-1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-6.283185307179586" upper="6.283185307179586" effort="28" velocity="3.15"/>
  </joint>

  <!-- m = 0.1879 (UR). COM: UR (0, 0, -0.001159) in DH frame 6 = this frame.
       Inertia: cylinder r = 0.0375, h = 0.0345 along this z axis (joint-6 axis). -->
  <link name="wrist_3_link">
    <inertial>
      <origin xyz="0 0 -0.001159" rpy="0 0 0"/>
      <mass value="0.1879"/>
      <inertia ixx="8.46959e-05" ixy="0" ixz="0" iyy="8.46959e-05" iyz="0" izz="0.000132117"/>
    </inertial>
  </link>

  <!-- Flange (REP-199: x out of the flange): x_flange = z_6, y_flange = x_6, z_flange = y_6. -->
  <joint name="wrist_3_flange_joint" type="fixed">
    <parent link="wrist_3_link"/>
    <child link="flange"/>
    <origin xyz="0 0 0" rpy="-1.5707963267948966 -1.5707963267948966 0"/>
  </joint>

  <!-- Pure frame: no mass. -->
  <link name="flange">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0"/>
      <inertia ixx="0" ixy="0" ixz="0" iyy="0" iyz="0" izz="0"/>
    </inertial>
  </link>

  <!-- tool0 (z out of the flange) = DH frame 6; same transform as ROS-I's flange-tool0. -->
  <joint name="flange_tool0_joint" type="fixed">
    <parent link="flange"/>
    <child link="tool0"/>
    <origin xyz="0 0 0" rpy="1.5707963267948966 0 1.5707963267948966"/>
  </joint>

  <!-- DEFAULT END EFFECTOR. Pure frame: no mass. -->
  <link name="tool0">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0"/>
      <inertia ixx="0" ixy="0" ixz="0" iyy="0" iyz="0" izz="0"/>
    </inertial>
  </link>

</robot>
