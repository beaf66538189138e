<?xml version="1.0" encoding="utf-8"?>
<!--
  Franka Emika Panda (FER) 7-DoF arm, no fingers.  Written for armkit from published numbers.

  DEFAULT END EFFECTOR: panda_hand_tcp
    (0.1034 m beyond the flange panda_link8 along its z axis, rotated -45 deg about z like
    Franka's hand; at q = 0 the TCP is at (0.088, 0, 0.8226) in panda_link0, pointing down).
  nq = 7 (panda_joint1 .. panda_joint7).

  SOURCES
  * Kinematics: Franka Control Interface documentation, "Robot and interface specifications",
    modified (Craig) Denavit-Hartenberg table:
        joint   a_{i-1} (m)   d_i (m)   alpha_{i-1} (rad)
        1       0             0.333     0
        2       0             0         -pi/2
        3       0             0.316      pi/2
        4       0.0825        0          pi/2
        5      -0.0825        0.384     -pi/2
        6       0             0          pi/2
        7       0.088         0          pi/2
        flange  0             0.107      0
    Each joint origin below is Rx(alpha_{i-1}) Tx(a_{i-1}) Tz(d_i), i.e.
    xyz = (a, -sin(alpha) d, cos(alpha) d), rpy = (alpha, 0, 0); the joint axis is the local z.
    Every link frame panda_linkN therefore coincides with Franka's DH frame N (the same
    geometry as franka_description).  Flange at q = 0: (0.088, 0, 0.333+0.316+0.384-0.107)
    = (0.088, 0, 0.926), z axis pointing down.
    Hand: panda_hand is the flange rotated by -pi/4 about z (franka_description's hand mount);
    panda_hand_tcp is 0.1034 m along the hand z axis (Franka's documented TCP offset).
  * Joint limits: Franka datasheet / FCI "Limits for Panda":
        q_min = (-2.8973, -1.7628, -2.8973, -3.0718, -2.8973, -0.0175, -2.8973) rad
        q_max = ( 2.8973,  1.7628,  2.8973, -0.0698,  2.8973,  3.7525,  2.8973) rad
        dq_max = (2.1750, 2.1750, 2.1750, 2.1750, 2.6100, 2.6100, 2.6100) rad/s
        tau_max = (87, 87, 87, 87, 12, 12, 12) N m
    (Note: q = 0 is outside the q4 and q6 ranges; it is still a valid point for FK.)
  * Link 1..7 inertials (mass, centre of mass and inertia tensor about the COM, in the link
    frame, i.e. the DH frame): C. Gaz, M. Cognetti, A. Oliva, P. Robuffo Giordano, A. De Luca,
    "Dynamic Identification of the Franka Emika Panda Robot With Retrieval of Feasible
    Parameters Using Penalty-Based Optimization", IEEE Robotics and Automation Letters 4(4),
    2019 (published parameter table; the same values are carried by franka_description).
    Identified WITHOUT the gripper: the hand is a separate body.
  * panda_link0 (base, fixed, never moves) and panda_hand inertials: franka_description
    (hand: 0.73 kg, COM (-0.01, 0, 0.03), diagonal inertia 0.001, 0.0025, 0.0017).
  * panda_link8 and panda_hand_tcp are pure frames: mass 0, zero inertia.
-->
<robot name="panda">

  <!-- Base. Inertial from franka_description (irrelevant for a fixed base). -->
  <link name="panda_link0">
    <inertial>
      <origin xyz="-0.041018 -0.00014 0.049974" rpy="0 0 0"/>
      <mass value="0.629769"/>
      <inertia ixx="0.00315" ixy="8.2904e-07" ixz="0.00015" iyy="0.00388" iyz="8.2299e-06" izz="0.004285"/>
    </inertial>
  </link>

  <!-- DH row 1: a0 = 0, d1 = 0.333, alpha0 = 0 -->
  <joint name="panda_joint1" type="revolute">
    <parent link="panda_link0"/>
    <child link="panda_link1"/>
    <origin xyz="0 0 0.333" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.8973" upper="2.8973" effort="87" velocity="2.1750"/>
  </joint>

  <!-- Gaz et al. 2019, link 1 -->
  <link name="panda_link1">
    <inertial>
      <origin xyz="3.875e-03 2.081e-03 -4.762e-02" rpy="0 0 0"/>
      <mass value="4.970684"/>
      <inertia ixx="7.0337e-01" ixy="-1.3900e-04" ixz="6.7720e-03" iyy="7.0661e-01" iyz="1.9169e-02" izz="9.1170e-03"/>
    </inertial>
  </link>

  <!-- DH row 2: a1 = 0, d2 = 0, alpha1 = -pi/2 -->
  <joint name="panda_joint2" type="revolute">
    <parent link="panda_link1"/>
    <child link="panda_link2"/>
    <origin xyz="0 0 0" rpy="-1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.7628" upper="1.7628" effort="87" velocity="2.1750"/>
  </joint>

  <!-- Gaz et al. 2019, link 2 -->
  <link name="panda_link2">
    <inertial>
      <origin xyz="-3.141e-03 -2.872e-02 3.495e-03" rpy="0 0 0"/>
      <mass value="0.646926"/>
      <inertia ixx="7.9620e-03" ixy="-3.9250e-03" ixz="1.0254e-02" iyy="2.8110e-02" iyz="7.0400e-04" izz="2.5995e-02"/>
    </inertial>
  </link>

  <!-- DH row 3: a2 = 0, d3 = 0.316, alpha2 = +pi/2  ->  xyz = (0, -0.316, 0) -->
  <joint name="panda_joint3" type="revolute">
    <parent link="panda_link2"/>
    <child link="panda_link3"/>
    <origin xyz="0 -0.316 0" rpy="1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.8973" upper="2.8973" effort="87" velocity="2.1750"/>
  </joint>

  <!-- Gaz et al. 2019, link 3 -->
  <link name="panda_link3">
    <inertial>
      <origin xyz="2.7518e-02 3.9252e-02 -6.6502e-02" rpy="0 0 0"/>
      <mass value="3.228604"/>
      <inertia ixx="3.7242e-02" ixy="-4.7610e-03" ixz="-1.1396e-02" iyy="3.6155e-02" iyz="-1.2805e-02" izz="1.0830e-02"/>
    </inertial>
  </link>

  <!-- DH row 4: a3 = 0.0825, d4 = 0, alpha3 = +pi/2 -->
  <joint name="panda_joint4" type="revolute">
    <parent link="panda_link3"/>
    <child link="panda_link4"/>
    <origin xyz="0.0825 0 0" rpy="1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.0718" upper="-0.0698" effort="87" velocity="2.1750"/>
  </joint>

  <!-- Gaz et al. 2019, link 4 -->
  <link name="panda_link4">
    <inertial>
      <origin xyz="-5.317e-02 1.04419e-01 2.7454e-02" rpy="0 0 0"/>
      <mass value="3.587895"/>
      <inertia ixx="2.5853e-02" ixy="7.7960e-03" ixz="-1.3320e-03" iyy="1.9552e-02" iyz="8.6410e-03" izz="2.8323e-02"/>
    </inertial>
  </link>

  <!-- DH row 5: a4 = -0.0825, d5 = 0.384, alpha4 = -pi/2  ->  xyz = (-0.0825, 0.384, 0) -->
  <joint name="panda_joint5" type="revolute">
    <parent link="panda_link4"/>
    <child link="panda_link5"/>
    <origin xyz="-0.0825 0.384 0" rpy="-1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.8973" upper="2.8973" effort="12" velocity="2.6100"/>
  </joint>

  <!-- Gaz et al. 2019, link 5 -->
  <link name="panda_link5">
    <inertial>
      <origin xyz="-1.1953e-02 4.1065e-02 -3.8437e-02" rpy="0 0 0"/>
      <mass value="1.225946"/>
      <inertia ixx="3.5549e-02" ixy="-2.1170e-03" ixz="-4.0370e-03" iyy="2.9474e-02" iyz="2.2900e-04" izz="8.6270e-03"/>
    </inertial>
  </link>

  <!-- DH row 6: a5 = 0, d6 = 0, alpha5 = +pi/2 -->
  <joint name="panda_joint6" type="revolute">
    <parent link="panda_link5"/>
    <child link="panda_link6"/>
    <origin xyz="0 0 0" rpy="1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-0.0175" upper="3.7525" effort="12" velocity="2.6100"/>
  </joint>

  <!-- Gaz et al. 2019, link 6 -->
  <link name="panda_link6">
    <inertial>
      <origin xyz="6.0149e-02 -1.4117e-02 -1.0517e-02" rpy="0 0 0"/>
      <mass value="1.666555"/>
      <inertia ixx="1.9640e-03" ixy="1.0900e-04" ixz="-1.1580e-03" iyy="4.3540e-03" iyz="3.4100e-04" izz="5.4330e-03"/>
    </inertial>
  </link>

  <!-- DH row 7: a6 = 0.088, d7 = 0, alpha6 = +pi/2 -->
  <joint name="panda_joint7" type="revolute">
    <parent link="panda_link6"/>
    <child link="panda_link7"/>
    <origin xyz="0.088 0 0" rpy="1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.8973" upper="2.8973" effort="12" velocity="2.6100"/>
  </joint>

  <!-- Gaz et al. 2019, link 7 (without gripper) -->
  <link name="panda_link7">
    <inertial>
      <origin xyz="1.0517e-02 -4.252e-03 6.1597e-02" rpy="0 0 0"/>
      <mass value="7.35522e-01"/>
      <inertia ixx="1.2516e-02" ixy="-4.2800e-04" ixz="-1.1960e-03" iyy="1.0027e-02" iyz="-7.4100e-04" izz="4.8150e-03"/>
    </inertial>
  </link>

  <!-- Flange: d = 0.107 along the link-7 z axis (Franka DH table, "flange" row). -->
  <joint name="panda_joint8" type="fixed">
    <parent link="panda_link7"/>
    <child link="panda_link8"/>
    <origin xyz="0 0 0.107" rpy="0 0 0"/>
  </joint>

  <!-- Pure frame (the flange): no mass. -->
  <link name="panda_link8">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0"/>
      <inertia ixx="0" ixy="0" ixz="0" iyy="0" iyz="0" izz="0"/>
    </inertial>
  </link>

  <!-- Franka hand mount: the flange rotated by -45 deg about z. -->
  <joint name="panda_hand_joint" type="fixed">
    <parent link="panda_link8"/>
    <child link="panda_hand"/>
    <origin xyz="0 0 0" rpy="0 0 -0.7853981633974483"/>
  </joint>

  <!-- Hand (fingers not modelled). Inertial from franka_description: 0.73 kg. -->
  <link name="panda_hand">
    <inertial>
      <origin xyz="-0.01 0 0.03" rpy="0 0 0"/>
      <mass value="0.73"/>
      <inertia ixx="0.001" ixy="0" ixz="0" iyy="0.0025" iyz="0" izz="0.0017"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0.03" rpy="0 0 0"/>
      <geometry>
        <box size="0.05 0.2 0.06"/>
      </geometry>
    </visual>
  </link>

  <!-- Tool centre point: 0.1034 m along the hand z axis (Franka's documented TCP). -->
  <joint name="panda_hand_tcp_joint" type="fixed">
    <parent link="panda_hand"/>
    <child link="panda_hand_tcp"/>
    <origin xyz="0 0 0.1034" rpy="0 0 0"/>
  </joint>

  <!-- DEFAULT END EFFECTOR. Pure frame: no mass. -->
  <link name="panda_hand_tcp">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0"/>
      <inertia ixx="0" ixy="0" ixz="0" iyy="0" iyz="0" izz="0"/>
    </inertial>
  </link>

</robot>
