<?xml version="1.0"?>
<!--
  taskgrasp mobile manipulator (thesis 2.2, 2.6; DESIGN.md "The simulated robot").

  Frames of thesis 2.6 (links of this file):
    B  base_footprint   base footprint frame on the floor, x forward, z up (root link)
    A  arm_base_link    manipulator base frame, on top of the PowerBot deck
    E  hokuyo_frame     eye-in-hand Hokuyo URG-04LX on the wrist: x looks along the approach,
                        the scan plane is E's x-y plane (the sim's lidar convention)
    G  grasp_frame      gripper frame 0.15 m in front of the SDH palm: +z the approach, +y the
                        thumb-to-fingers closing axis (the grasp-type frame g of the grasp module)

  Geometry (m, rad):
    PowerBot base: the appendix-B footprint polygon spans x -0.545 .. 0.370, y -0.350 .. 0.350;
      its visual is that bounding box from 0.03 m to the deck at 0.48 m (URDF has no prisms;
      the exact polygon is used by navigation from defaults.yaml).
    Mast with the Velodyne HDL-32E at 1.80 m above B; SICK LMS100 above the front bumper.
    Arm (Schunk PowerCube style, 6 revolute joints, spherical wrist): A -> shoulder 0.250,
      shoulder -> elbow 0.408, elbow -> wrist 0.3165, wrist -> flange 0.1927; roll joints
      +-3.14, pitch joints +-1.97, 2 rad/s. At q = 0 the arm points straight up.
    SDH: palm at the flange; two fingers on a shared (mimicked) knuckle axis 0 .. pi/2 at
      (0.019, +-0.033, 0.0745) and the thumb at (-0.038, 0, 0.0745) in the palm frame;
      proximal links 0.0865, distal 0.0685; hand mass 1.95 kg.
  Collision geometry is the visual geometry grown by 1 cm (thesis 2.10: collision models
  slightly larger than the physical dimensions). The link tubes stop short of the elbow and
  wrist, whose pitch modules are covered by wider discs (radius 0.105 / 0.090 m about the pitch
  axis), so that the arm can fold to about 100 deg at the elbow and wrist without its own tubes
  touching, as the PowerCube modules do.
-->
<robot name="taskgrasp_powerbot_powercube_sdh">

  <material name="powerbot_red"><color rgba="0.75 0.10 0.10 1.0"/></material>
  <material name="cube_grey"><color rgba="0.60 0.60 0.62 1.0"/></material>
  <material name="sensor_black"><color rgba="0.10 0.10 0.10 1.0"/></material>
  <material name="sdh_blue"><color rgba="0.20 0.30 0.70 1.0"/></material>

  <!-- B: base footprint frame -->
  <link name="base_footprint"/>

  <joint name="base_joint" type="fixed">
    <parent link="base_footprint"/>
    <child link="base_link"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
  </joint>

  <link name="base_link">
    <inertial>
      <origin xyz="-0.0875 0 0.25"/>
      <mass value="120.0"/>
      <inertia ixx="6.5" ixy="0" ixz="0" iyy="9.0" iyz="0" izz="12.0"/>
    </inertial>
    <visual>
      <origin xyz="-0.0875 0 0.255" rpy="0 0 0"/>
      <geometry><box size="0.915 0.700 0.450"/></geometry>
      <material name="powerbot_red"/>
    </visual>
    <collision>
      <origin xyz="-0.0875 0 0.255" rpy="0 0 0"/>
      <geometry><box size="0.935 0.720 0.470"/></geometry>
    </collision>
  </link>

  <!-- Mast behind the arm carrying the Velodyne at 1.80 m above B -->
  <joint name="mast_joint" type="fixed">
    <parent link="base_link"/>
    <child link="mast_link"/>
    <origin xyz="-0.400 0 0.480" rpy="0 0 0"/>
  </joint>

  <link name="mast_link">
    <visual>
      <origin xyz="0 0 0.625"/>
      <geometry><cylinder radius="0.030" length="1.250"/></geometry>
      <material name="cube_grey"/>
    </visual>
    <collision>
      <origin xyz="0 0 0.625"/>
      <geometry><cylinder radius="0.040" length="1.270"/></geometry>
    </collision>
  </link>

  <joint name="velodyne_joint" type="fixed">
    <parent link="base_footprint"/>
    <child link="velodyne_link"/>
    <origin xyz="-0.400 0 1.800" rpy="0 0 0"/>
  </joint>

  <!-- Velodyne HDL-32E: frame at the optical centre (1.80 m) -->
  <link name="velodyne_link">
    <visual>
      <origin xyz="0 0 0"/>
      <geometry><cylinder radius="0.043" length="0.145"/></geometry>
      <material name="sensor_black"/>
    </visual>
    <collision>
      <origin xyz="0 0 0"/>
      <geometry><cylinder radius="0.053" length="0.165"/></geometry>
    </collision>
  </link>

  <!-- SICK LMS100 above the front bumper (inside the base's collision box) -->
  <joint name="sick_joint" type="fixed">
    <parent link="base_link"/>
    <child link="sick_link"/>
    <origin xyz="0.300 0 0.300" rpy="0 0 0"/>
  </joint>

  <link name="sick_link">
    <visual>
      <origin xyz="0 0 0"/>
      <geometry><box size="0.105 0.102 0.152"/></geometry>
      <material name="sensor_black"/>
    </visual>
  </link>

  <!-- A: arm base on the deck -->
  <joint name="arm_mount_joint" type="fixed">
    <parent link="base_link"/>
    <child link="arm_base_link"/>
    <origin xyz="0.100 0 0.480" rpy="0 0 0"/>
  </joint>

  <link name="arm_base_link">
    <visual>
      <origin xyz="0 0 0.025"/>
      <geometry><cylinder radius="0.080" length="0.050"/></geometry>
      <material name="cube_grey"/>
    </visual>
    <collision>
      <origin xyz="0 0 0.025"/>
      <geometry><cylinder radius="0.090" length="0.050"/></geometry>
    </collision>
  </link>

  <!-- Joint 1: base roll -->
  <joint name="arm_joint_1" type="revolute">
    <parent link="arm_base_link"/>
    <child link="arm_link_1"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.14" upper="3.14" effort="200" velocity="2.0"/>
  </joint>

  <link name="arm_link_1">
    <inertial><origin xyz="0 0 0.15"/><mass value="3.6"/>
      <inertia ixx="0.02" ixy="0" ixz="0" iyy="0.02" iyz="0" izz="0.01"/></inertial>
    <visual>
      <origin xyz="0 0 0.150"/>
      <geometry><cylinder radius="0.060" length="0.200"/></geometry>
      <material name="cube_grey"/>
    </visual>
    <collision>
      <origin xyz="0 0 0.145"/>
      <geometry><cylinder radius="0.070" length="0.170"/></geometry>
    </collision>
  </link>

  <!-- Joint 2: shoulder pitch, 0.250 m above A -->
  <joint name="arm_joint_2" type="revolute">
    <parent link="arm_link_1"/>
    <child link="arm_link_2"/>
    <origin xyz="0 0 0.250" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1.97" upper="1.97" effort="200" velocity="2.0"/>
  </joint>

  <link name="arm_link_2">
    <inertial><origin xyz="0 0 0.204"/><mass value="3.0"/>
      <inertia ixx="0.05" ixy="0" ixz="0" iyy="0.05" iyz="0" izz="0.005"/></inertial>
    <visual>
      <origin xyz="0 0 0.204"/>
      <geometry><cylinder radius="0.055" length="0.408"/></geometry>
      <material name="cube_grey"/>
    </visual>
    <collision>
      <origin xyz="0 0 0.204"/>
      <geometry><cylinder radius="0.065" length="0.178"/></geometry>
    </collision>
    <!-- the shoulder module around the pitch axis -->
    <collision>
      <origin xyz="0 0 0" rpy="1.5708 0 0"/>
      <geometry><cylinder radius="0.070" length="0.150"/></geometry>
    </collision>
  </link>

  <!-- Joint 3: elbow pitch, 0.408 m above the shoulder -->
  <joint name="arm_joint_3" type="revolute">
    <parent link="arm_link_2"/>
    <child link="arm_link_3"/>
    <origin xyz="0 0 0.408" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1.97" upper="1.97" effort="150" velocity="2.0"/>
  </joint>

  <!-- Elbow module (pitch cube) -->
  <link name="arm_link_3">
    <inertial><origin xyz="0 0 0"/><mass value="2.0"/>
      <inertia ixx="0.005" ixy="0" ixz="0" iyy="0.005" iyz="0" izz="0.005"/></inertial>
    <visual>
      <origin xyz="0 0 0" rpy="1.5708 0 0"/>
      <geometry><cylinder radius="0.060" length="0.120"/></geometry>
      <material name="cube_grey"/>
    </visual>
    <collision>
      <origin xyz="0 0 0" rpy="1.5708 0 0"/>
      <geometry><cylinder radius="0.105" length="0.140"/></geometry>
    </collision>
  </link>

  <!-- Joint 4: forearm roll at the elbow -->
  <joint name="arm_joint_4" type="revolute">
    <parent link="arm_link_3"/>
    <child link="arm_link_4"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.14" upper="3.14" effort="100" velocity="2.0"/>
  </joint>

  <link name="arm_link_4">
    <inertial><origin xyz="0 0 0.158"/><mass value="2.0"/>
      <inertia ixx="0.02" ixy="0" ixz="0" iyy="0.02" iyz="0" izz="0.003"/></inertial>
    <visual>
      <origin xyz="0 0 0.158"/>
      <geometry><cylinder radius="0.050" length="0.3165"/></geometry>
      <material name="cube_grey"/>
    </visual>
    <collision>
      <origin xyz="0 0 0.15825"/>
      <geometry><cylinder radius="0.060" length="0.1065"/></geometry>
    </collision>
  </link>

  <!-- Joint 5: wrist pitch, 0.3165 m from the elbow -->
  <joint name="arm_joint_5" type="revolute">
    <parent link="arm_link_4"/>
    <child link="arm_link_5"/>
    <origin xyz="0 0 0.3165" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1.97" upper="1.97" effort="60" velocity="2.0"/>
  </joint>

  <!-- Wrist module (pitch cube) -->
  <link name="arm_link_5">
    <inertial><origin xyz="0 0 0"/><mass value="1.2"/>
      <inertia ixx="0.002" ixy="0" ixz="0" iyy="0.002" iyz="0" izz="0.002"/></inertial>
    <visual>
      <origin xyz="0 0 0" rpy="1.5708 0 0"/>
      <geometry><cylinder radius="0.050" length="0.110"/></geometry>
      <material name="cube_grey"/>
    </visual>
    <collision>
      <origin xyz="0 0 0" rpy="1.5708 0 0"/>
      <geometry><cylinder radius="0.090" length="0.130"/></geometry>
    </collision>
  </link>

  <!-- Joint 6: wrist roll -->
  <joint name="arm_joint_6" type="revolute">
    <parent link="arm_link_5"/>
    <child link="arm_link_6"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.14" upper="3.14" effort="40" velocity="2.0"/>
  </joint>

  <!-- Wrist-to-flange section: 0.1927 m -->
  <link name="arm_link_6">
    <inertial><origin xyz="0 0 0.12"/><mass value="0.8"/>
      <inertia ixx="0.002" ixy="0" ixz="0" iyy="0.002" iyz="0" izz="0.001"/></inertial>
    <visual>
      <origin xyz="0 0 0.125"/>
      <geometry><cylinder radius="0.045" length="0.135"/></geometry>
      <material name="cube_grey"/>
    </visual>
    <collision>
      <origin xyz="0 0 0.14125"/>
      <geometry><cylinder radius="0.055" length="0.0825"/></geometry>
    </collision>
  </link>

  <joint name="flange_joint" type="fixed">
    <parent link="arm_link_6"/>
    <child link="arm_flange"/>
    <origin xyz="0 0 0.1927" rpy="0 0 0"/>
  </joint>

  <link name="arm_flange"/>

  <!-- Hokuyo URG-04LX on the wrist, beside the hand ("above the wrist") -->
  <joint name="hokuyo_mount_joint" type="fixed">
    <parent link="arm_link_6"/>
    <child link="hokuyo_link"/>
    <origin xyz="0.085 0 0.150" rpy="0 0 0"/>
  </joint>

  <link name="hokuyo_link">
    <visual>
      <origin xyz="0 0 0"/>
      <geometry><box size="0.050 0.050 0.070"/></geometry>
      <material name="sensor_black"/>
    </visual>
    <collision>
      <origin xyz="0 0 0"/>
      <geometry><box size="0.070 0.070 0.090"/></geometry>
    </collision>
  </link>

  <!-- E: x along the flange's z (the approach), y along the flange's y, z = x cross y -->
  <joint name="hokuyo_frame_joint" type="fixed">
    <parent link="hokuyo_link"/>
    <child link="hokuyo_frame"/>
    <origin xyz="0 0 0.020" rpy="0 -1.5707963267948966 0"/>
  </joint>

  <link name="hokuyo_frame"/>

  <!-- SDH palm at the flange -->
  <joint name="sdh_mount_joint" type="fixed">
    <parent link="arm_flange"/>
    <child link="sdh_palm"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
  </joint>

  <link name="sdh_palm">
    <inertial><origin xyz="0 0 0.04"/><mass value="1.35"/>
      <inertia ixx="0.002" ixy="0" ixz="0" iyy="0.002" iyz="0" izz="0.002"/></inertial>
    <visual>
      <origin xyz="0 0 0.03725"/>
      <geometry><cylinder radius="0.050" length="0.0745"/></geometry>
      <material name="sdh_blue"/>
    </visual>
    <collision>
      <origin xyz="0 0 0.03225"/>
      <geometry><cylinder radius="0.060" length="0.0645"/></geometry>
    </collision>
  </link>

  <!-- G: 0.15 m in front of the palm; +y_G = +x_palm (thumb -> fingers), +x_G = -y_palm -->
  <joint name="grasp_frame_joint" type="fixed">
    <parent link="sdh_palm"/>
    <child link="grasp_frame"/>
    <origin xyz="0 0 0.150" rpy="0 0 -1.5707963267948966"/>
  </joint>

  <link name="grasp_frame"/>

  <!-- Finger 1 (+y side): shared knuckle axis about the palm's z; its local x points at the
       palm axis (-x_palm), so positive proximal/distal angles curl the finger inwards. -->
  <joint name="sdh_knuckle_joint" type="revolute">
    <parent link="sdh_palm"/>
    <child link="sdh_finger_1_knuckle"/>
    <origin xyz="0.019 0.033 0.0745" rpy="0 0 3.141592653589793"/>
    <axis xyz="0 0 1"/>
    <limit lower="0" upper="1.5708" effort="5" velocity="1.0"/>
  </joint>
  <link name="sdh_finger_1_knuckle"/>

  <joint name="sdh_finger_1_proximal_joint" type="revolute">
    <parent link="sdh_finger_1_knuckle"/>
    <child link="sdh_finger_1_proximal"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1.5708" upper="1.5708" effort="5" velocity="1.0"/>
  </joint>
  <link name="sdh_finger_1_proximal">
    <visual><origin xyz="0 0 0.04325"/><geometry><box size="0.030 0.030 0.0865"/></geometry>
      <material name="sdh_blue"/></visual>
    <collision><origin xyz="0 0 0.045"/><geometry><box size="0.040 0.040 0.066"/></geometry></collision>
  </link>

  <joint name="sdh_finger_1_distal_joint" type="revolute">
    <parent link="sdh_finger_1_proximal"/>
    <child link="sdh_finger_1_distal"/>
    <origin xyz="0 0 0.0865" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1.5708" upper="1.5708" effort="5" velocity="1.0"/>
  </joint>
  <link name="sdh_finger_1_distal">
    <visual><origin xyz="0 0 0.03425"/><geometry><box size="0.025 0.025 0.0685"/></geometry>
      <material name="sdh_blue"/></visual>
    <collision><origin xyz="0 0 0.040"/><geometry><box size="0.035 0.035 0.058"/></geometry></collision>
  </link>

  <!-- Finger 2 (-y side): same knuckle axis, mirrored (mimic, multiplier -1) -->
  <joint name="sdh_knuckle_2_joint" type="revolute">
    <parent link="sdh_palm"/>
    <child link="sdh_finger_2_knuckle"/>
    <origin xyz="0.019 -0.033 0.0745" rpy="0 0 3.141592653589793"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.5708" upper="0" effort="5" velocity="1.0"/>
    <mimic joint="sdh_knuckle_joint" multiplier="-1.0" offset="0.0"/>
  </joint>
  <link name="sdh_finger_2_knuckle"/>

  <joint name="sdh_finger_2_proximal_joint" type="revolute">
    <parent link="sdh_finger_2_knuckle"/>
    <child link="sdh_finger_2_proximal"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1.5708" upper="1.5708" effort="5" velocity="1.0"/>
  </joint>
  <link name="sdh_finger_2_proximal">
    <visual><origin xyz="0 0 0.04325"/><geometry><box size="0.030 0.030 0.0865"/></geometry>
      <material name="sdh_blue"/></visual>
    <collision><origin xyz="0 0 0.045"/><geometry><box size="0.040 0.040 0.066"/></geometry></collision>
  </link>

  <joint name="sdh_finger_2_distal_joint" type="revolute">
    <parent link="sdh_finger_2_proximal"/>
    <child link="sdh_finger_2_distal"/>
    <origin xyz="0 0 0.0865" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1.5708" upper="1.5708" effort="5" velocity="1.0"/>
  </joint>
  <link name="sdh_finger_2_distal">
    <visual><origin xyz="0 0 0.03425"/><geometry><box size="0.025 0.025 0.0685"/></geometry>
      <material name="sdh_blue"/></visual>
    <collision><origin xyz="0 0 0.040"/><geometry><box size="0.035 0.035 0.058"/></geometry></collision>
  </link>

  <!-- Thumb (-x side, no knuckle rotation): local x = +x_palm, towards the axis -->
  <joint name="sdh_thumb_base_joint" type="fixed">
    <parent link="sdh_palm"/>
    <child link="sdh_thumb_knuckle"/>
    <origin xyz="-0.038 0 0.0745" rpy="0 0 0"/>
  </joint>
  <link name="sdh_thumb_knuckle"/>

  <joint name="sdh_thumb_proximal_joint" type="revolute">
    <parent link="sdh_thumb_knuckle"/>
    <child link="sdh_thumb_proximal"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1.5708" upper="1.5708" effort="5" velocity="1.0"/>
  </joint>
  <link name="sdh_thumb_proximal">
    <visual><origin xyz="0 0 0.04325"/><geometry><box size="0.030 0.030 0.0865"/></geometry>
      <material name="sdh_blue"/></visual>
    <collision><origin xyz="0 0 0.045"/><geometry><box size="0.040 0.040 0.066"/></geometry></collision>
  </link>

  <joint name="sdh_thumb_distal_joint" type="revolute">
    <parent link="sdh_thumb_proximal"/>
    <child link="sdh_thumb_distal"/>
    <origin xyz="0 0 0.0865" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1.5708" upper="1.5708" effort="5" velocity="1.0"/>
  </joint>
  <link name="sdh_thumb_distal">
    <visual><origin xyz="0 0 0.03425"/><geometry><box size="0.025 0.025 0.0685"/></geometry>
      <material name="sdh_blue"/></visual>
    <collision><origin xyz="0 0 0.040"/><geometry><box size="0.035 0.035 0.058"/></geometry></collision>
  </link>

</robot>
