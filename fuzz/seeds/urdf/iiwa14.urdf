<?xml version="1.0" encoding="utf-8"?>
<!--
  KUKA LBR iiwa 14 R820 7-DoF arm.  Written for armkit from published numbers.

  DEFAULT END EFFECTOR: iiwa_link_ee
    (the media flange, 0.126 m beyond the joint-6 axis; tool0 is the same frame under the
    ROS-Industrial name).  nq = 7.

  SOURCES
  * Kinematics: KUKA LBR iiwa 14 R820 specification (dimension drawing):
    base to joint-2 axis d1 = 0.36 m (0.1575 + 0.2025), joint-2 to joint-4 axis d3 = 0.42 m
    (0.2045 + 0.2155), joint-4 to joint-6 axis d5 = 0.40 m (0.1845 + 0.2155), joint-6 axis to
    flange d7 = 0.126 m (0.081 + 0.045).  The split of each distance between the two links
    (where the intermediate link frames sit) is the one of the widely used iiwa_description
    (IFL-CAMP iiwa_stack).  Layout: at q = 0 every link frame is parallel to the base frame,
    all origins lie on the base z axis, and the joint axes alternate z, y, z, -y, z, y, z
    (as in ROS-Industrial's kuka_lbr_iiwa_support).  At q = 0 the arm stands straight up
    with the flange at (0, 0, 1.306).
  * Position limits: KUKA datasheet, +-170, +-120, +-170, +-120, +-170, +-120, +-175 deg.
  * Velocity limits: KUKA datasheet (LBR iiwa 14 R820), 85, 85, 100, 75, 130, 135, 135 deg/s
    = 1.4835, 1.4835, 1.7453, 1.3090, 2.2689, 2.3562, 2.3562 rad/s.
  * Effort limits: KUKA datasheet maximum torques 320, 320, 176, 176, 110, 40, 40 N m.
  * Inertials: iiwa_description (IFL-CAMP iiwa_stack, iiwa14.xacro): masses
    (link 0..7) 5, 4, 4, 3, 2.7, 1.7, 1.8, 0.3 kg with diagonal inertias.  That description
    places its link frames with rpy rotations (every joint axis is its local z); its COMs and
    diagonal inertias have been re-expressed here in the base-parallel link frames of this file
    (exact axis permutations, no approximation):
        link  iiwa_description COM      here               iiwa_description I (xx yy zz)  here
        1     (0, -0.03, 0.12)          same               (0.1, 0.09, 0.02)             same
        2     (0.0003, 0.059, 0.042)    (-0.0003, 0.042, 0.059)  (0.05, 0.018, 0.044)    (0.05, 0.044, 0.018)
        3     (0, 0.03, 0.13)           same               (0.08, 0.075, 0.01)           same
        4     (0, 0.067, 0.034)         (0, -0.034, 0.067) (0.03, 0.01, 0.029)           (0.03, 0.029, 0.01)
        5     (0.0001, 0.021, 0.076)    (-0.0001, -0.021, 0.076) (0.02, 0.018, 0.005)    same
        6     (0, 0.0006, 0.0004)       (0, 0.0004, 0.0006) (0.005, 0.0036, 0.0047)      (0.005, 0.0047, 0.0036)
        7     (0, 0, 0.02)              same               (0.001, 0.001, 0.001)         same
  * iiwa_link_ee and tool0 are pure frames: mass 0, zero inertia.
-->
<robot name="iiwa14">

  <!-- Base (fixed). iiwa_description: 5 kg. -->
  <link name="iiwa_link_0">
    <inertial>
      <origin xyz="-0.1 0 0.07" rpy="0 0 0"/>
      <mass value="5"/>
      <inertia ixx="0.05" ixy="0" ixz="0" iyy="0.06" iyz="0" izz="0.03"/>
    </inertial>
  </link>

  <!-- A1 about z, 0.1575 above the base. -->
  <joint name="iiwa_joint_1" type="revolute">
    <parent link="iiwa_link_0"/>
    <child link="iiwa_link_1"/>
    <origin xyz="0 0 0.1575" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.9670597283903604" upper="2.9670597283903604" effort="320" velocity="1.4835298641951802"/>
  </joint>

  <link name="iiwa_link_1">
    <inertial>
      <origin xyz="0 -0.03 0.12" rpy="0 0 0"/>
      <mass value="4"/>
      <inertia ixx="0.1" ixy="0" ixz="0" iyy="0.09" iyz="0" izz="0.02"/>
    </inertial>
  </link>

  <!-- A2 about y, at 0.36 (0.1575 + 0.2025) above the base. -->
  <joint name="iiwa_joint_2" type="revolute">
    <parent link="iiwa_link_1"/>
    <child link="iiwa_link_2"/>
    <origin xyz="0 0 0.2025" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.0943951023931953" upper="2.0943951023931953" effort="320" velocity="1.4835298641951802"/>
  </joint>

  <link name="iiwa_link_2">
    <inertial>
      <origin xyz="-0.0003 0.042 0.059" rpy="0 0 0"/>
      <mass value="4"/>
      <inertia ixx="0.05" ixy="0" ixz="0" iyy="0.044" iyz="0" izz="0.018"/>
    </inertial>
  </link>

  <!-- A3 about z. -->
  <joint name="iiwa_joint_3" type="revolute">
    <parent link="iiwa_link_2"/>
    <child link="iiwa_link_3"/>
    <origin xyz="0 0 0.2045" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.9670597283903604" upper="2.9670597283903604" effort="176" velocity="1.7453292519943295"/>
  </joint>

  <link name="iiwa_link_3">
    <inertial>
      <origin xyz="0 0.03 0.13" rpy="0 0 0"/>
      <mass value="3"/>
      <inertia ixx="0.08" ixy="0" ixz="0" iyy="0.075" iyz="0" izz="0.01"/>
    </inertial>
  </link>

  <!-- A4 about -y, at 0.36 + 0.42 = 0.78 above the base. -->
  <joint name="iiwa_joint_4" type="revolute">
    <parent link="iiwa_link_3"/>
    <child link="iiwa_link_4"/>
    <origin xyz="0 0 0.2155" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-2.0943951023931953" upper="2.0943951023931953" effort="176" velocity="1.3089969389957472"/>
  </joint>

  <link name="iiwa_link_4">
    <inertial>
      <origin xyz="0 -0.034 0.067" rpy="0 0 0"/>
      <mass value="2.7"/>
      <inertia ixx="0.03" ixy="0" ixz="0" iyy="0.029" iyz="0" izz="0.01"/>
    </inertial>
  </link>

  <!-- A5 about z. -->
  <joint name="iiwa_joint_5" type="revolute">
    <parent link="iiwa_link_4"/>
    <child link="iiwa_link_5"/>
    <origin xyz="0 0 0.1845" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.9670597283903604" upper="2.9670597283903604" effort="110" velocity="2.2689280275926285"/>
  </joint>

  <link name="iiwa_link_5">
    <inertial>
      <origin xyz="-0.0001 -0.021 0.076" rpy="0 0 0"/>
      <mass value="1.7"/>
      <inertia ixx="0.02" ixy="0" ixz="0" iyy="0.018" iyz="0" izz="0.005"/>
    </inertial>
  </link>

  <!-- A6 about y, at 0.78 + 0.40 = 1.18 above the base. -->
  <joint name="iiwa_joint_6" type="revolute">
    <parent link="iiwa_link_5"/>
    <child link="iiwa_link_6"/>
    <origin xyz="0 0 0.2155" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-2.0943951023931953" upper="2.0943951023931953" effort="40" velocity="2.356194490192345"/>
  </joint>

  <link name="iiwa_link_6">
    <inertial>
      <origin xyz="0 0.0004 0.0006" rpy="0 0 0"/>
      <mass value="1.8"/>
      <inertia ixx="0.005" ixy="0" ixz="0" iyy="0.0047" iyz="0" izz="0.0036"/>
    </inertial>
  </link>

  <!-- A7 about z. -->
  <joint name="iiwa_joint_7" type="revolute">
    <parent link="iiwa_link_6"/>
    <child link="iiwa_link_7"/>
    <origin xyz="0 0 0.081" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.0543261909900763" upper="3.0543261909900763" effort="40" velocity="2.356194490192345"/>
  </joint>

  <link name="iiwa_link_7">
    <inertial>
      <origin xyz="0 0 0.02" rpy="0 0 0"/>
      <mass value="0.3"/>
      <inertia ixx="0.001" ixy="0" ixz="0" iyy="0.001" iyz="0" izz="0.001"/>
    </inertial>
  </link>

  <!-- Media flange: 0.081 + 0.045 = 0.126 beyond the joint-6 axis; at q = 0 at z = 1.306. -->
  <joint name="iiwa_joint_ee" type="fixed">
    <parent link="iiwa_link_7"/>
    <child link="iiwa_link_ee"/>
    <origin xyz="0 0 0.045" rpy="0 0 0"/>
  </joint>

  <!-- DEFAULT END EFFECTOR. Pure frame: no mass. -->
  <link name="iiwa_link_ee">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0"/>
      <inertia ixx="0" ixy="0" ixz="0" iyy="0" iyz="0" izz="0"/>
    </inertial>
  </link>

  <!-- ROS-Industrial name for the same flange frame. -->
  <joint name="iiwa_joint_tool0" type="fixed">
    <parent link="iiwa_link_ee"/>
    <child link="tool0"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
  </joint>

  <link name="tool0">
    <inertial>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <mass value="0"/>
      <inertia ixx="0" ixy="0" ixz="0" iyy="0" iyz="0" izz="0"/>
    </inertial>
  </link>

</robot>
