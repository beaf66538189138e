<?xml version="1.0" encoding="utf-8"?>
<!--
  Planar 3R arm (textbook test robot), moving in the x-y plane of base_link.
  Written for armkit; no external source: every number is a chosen textbook value.

  DEFAULT END EFFECTOR: tool (the tip of link 3).  nq = 3.

  PARAMETERS
  * Link lengths along x: l1 = 1.0 m, l2 = 0.8 m, l3 = 0.5 m.  All joint axes are +z.
  * Masses m1 = 1.0 kg, m2 = 0.7 kg, m3 = 0.4 kg, each a uniform thin rod: COM at mid-link,
    Izz = m_i l_i^2 / 12 about the COM (0.0833333, 0.0373333, 0.0083333).
    The other diagonal entries (Ixx, Iyy) are 1e-6 placeholders: with every axis along z and
    the motion planar they do not enter the joint-space dynamics.  (They are PSD but not
    "physically consistent": a true rod along x has Iyy = Izz.)
  * Joint limits (arbitrary, no physical robot): +-pi rad, 10 rad/s, 100 N m.

  CLOSED-FORM FORWARD KINEMATICS of tool in base_link
  (c1 = cos q1, c12 = cos(q1 + q2), c123 = cos(q1 + q2 + q3), s likewise):
      x   = l1 c1 + l2 c12 + l3 c123   = 1.0 c1 + 0.8 c12 + 0.5 c123
      y   = l1 s1 + l2 s12 + l3 s123   = 1.0 s1 + 0.8 s12 + 0.5 s123
      z   = 0
      phi = q1 + q2 + q3               (rotation of tool about z)
  At q = 0: tool at (2.3, 0, 0) with identity orientation.
-->
<robot name="planar3r">

  <!-- Fixed base frame: pure frame, no mass. -->
  <link name="base_link">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0"/>
      <inertia ixx="0" ixy="0" ixz="0" iyy="0" iyz="0" izz="0"/>
    </inertial>
  </link>

  <!-- Joint 1 about +z, at the base origin -->
  <joint name="joint1" type="revolute">
    <parent link="base_link"/>
    <child link="link1"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.141592653589793" upper="3.141592653589793" effort="100" velocity="10"/>
  </joint>

  <!-- Link 1: l = 1 m along x, m = 1 kg, uniform thin rod: COM at l/2,
       Izz = m l^2 / 12 = 1 * 1^2 / 12; Ixx = Iyy = 1e-6 (placeholders). -->
  <link name="link1">
    <inertial>
      <origin xyz="0.5 0 0" rpy="0 0 0"/>
      <mass value="1.0"/>
      <inertia ixx="1e-06" ixy="0" ixz="0" iyy="1e-06" iyz="0" izz="0.08333333333333333"/>
    </inertial>
    <visual>
      <origin xyz="0.5 0 0" rpy="0 0 0"/>
      <geometry>
        <box size="1.0 0.04 0.04"/>
      </geometry>
    </visual>
  </link>

  <!-- Joint 2 about +z, at the tip of link 1 (x = 1 in link1) -->
  <joint name="joint2" type="revolute">
    <parent link="link1"/>
    <child link="link2"/>
    <origin xyz="1.0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.141592653589793" upper="3.141592653589793" effort="100" velocity="10"/>
  </joint>

  <!-- Link 2: l = 0.8 m along x, m = 0.7 kg, uniform thin rod: COM at l/2,
       Izz = m l^2 / 12 = 0.7 * 0.8^2 / 12; Ixx = Iyy = 1e-6 (placeholders). -->
  <link name="link2">
    <inertial>
      <origin xyz="0.4 0 0" rpy="0 0 0"/>
      <mass value="0.7"/>
      <inertia ixx="1e-06" ixy="0" ixz="0" iyy="1e-06" iyz="0" izz="0.03733333333333333"/>
    </inertial>
    <visual>
      <origin xyz="0.4 0 0" rpy="0 0 0"/>
      <geometry>
        <box size="0.8 0.04 0.04"/>
      </geometry>
    </visual>
  </link>

  <!-- Joint 3 about +z, at the tip of link 2 (x = 0.8 in link2) -->
  <joint name="joint3" type="revolute">
    <parent link="link2"/>
    <child link="link3"/>
    <origin xyz="0.8 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.141592653589793" upper="3.141592653589793" effort="100" velocity="10"/>
  </joint>

  <!-- Link 3: l = 0.5 m along x, m = 0.4 kg, uniform thin rod: COM at l/2,
       Izz = m l^2 / 12 = 0.4 * 0.5^2 / 12; Ixx = Iyy = 1e-6 (placeholders). -->
  <link name="link3">
    <inertial>
      <origin xyz="0.25 0 0" rpy="0 0 0"/>
      <mass value="0.4"/>
      <inertia ixx="1e-06" ixy="0" ixz="0" iyy="1e-06" iyz="0" izz="0.008333333333333333"/>
    </inertial>
    <visual>
      <origin xyz="0.25 0 0" rpy="0 0 0"/>
      <geometry>
        <box size="0.5 0.04 0.04"/>
      </geometry>
    </visual>
  </link>

  <!-- Tool at the tip of link 3. -->
  <joint name="tool_joint" type="fixed">
    <parent link="link3"/>
    <child link="tool"/>
    <origin xyz="0.5 0 0" rpy="0 0 0"/>
  </joint>

  <!-- DEFAULT END EFFECTOR. Pure frame: no mass. -->
  <link name="tool">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0"/>
      <inertia ixx="0" ixy="0" ixz="0" iyy="0" iyz="0" izz="0"/>
    </inertial>
  </link>

</robot>
