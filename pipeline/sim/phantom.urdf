<?xml version="1.0"?>
<!--
  PHANToM-like 3-DoF haptic arm with the published geometry and mass properties of the PHANToM
  Premium 1.5: waist (vertical axis), shoulder and a parallelogram-driven elbow (horizontal axes),
  plus a retrofitted pen whose tip is the end effector (as in the paper's Figure 4).

  Source of the link lengths, masses and inertias:
  [1] M. C. Cavusoglu, D. Feygin, "Kinematics and dynamics of PHANToM(TM) model 1.5 haptic
      interface", Technical Memorandum UCB/ERL M01/15, University of California, Berkeley, 2001.
  [2] M. C. Cavusoglu, D. Feygin, F. Tendick, "A critical study of the mechanical and electrical
      properties of the PHANToM haptic interface and improvements for high performance control",
      Presence 11(6):555-568, 2002 (the same model).
  The Premium 1.5 is the PHANToM whose link masses and inertias are published (we found none for the
  Desktop or the Omni).  The paper's Desktop has the same mechanism (waist, shoulder, parallelogram
  elbow) at a smaller scale: L1 = L2 = 0.135 m for the Omni/Desktop class in A. Jarillo-Silva et al.,
  "PHANToM OMNI haptic device: kinematic and manipulability", CERMA 2009, which gives no masses.
  The numbers are the memo's, as reproduced in an independent open-source C++ implementation of the
  model; tests/test_sim.py checks that pybullet's M(q) and G(q) of this file equal the closed form
  of [1] to rounding, and C(q, q') q' the one that form's M implies (Lagrange's equations).

  Bodies of [1] and the links that carry them (x along each link, y the joint axis):
    body be (upper arm with its capstan and counterweight), rotates with theta2 about the shoulder:
        link upper_arm, m_be = 0.2359 kg, centre of mass at l5 = -0.0368 m (behind the shoulder).
    body a (forearm), pivots at the elbow, l1 = 0.215 m from the shoulder, rotates with theta3:
        link forearm, m_a = 0.0202 kg at l2 / 2, l2 = 0.170 m.
    body df (the elbow drive's crank with its counterweight), rotates with theta3 about the shoulder:
        link crank, m_df = 0.1906 kg at -l6, l6 = 0.0527 m (opposite the crank pin).
    body c (the parallelogram's link parallel to the upper arm), pivots on the crank pin l3 = 0.0325 m
        from the shoulder, rotates with theta2: link link_c, m_c = 0.0249 kg at l1 / 2.
    the waist: I_base,yy = 11.87e-4 kg m^2 about the vertical axis (turret izz).
  [1] gives the inertias of be and df about the shoulder axis and those of a and c about their
  centres of mass; a URDF wants the latter, so be and df are shifted by the parallel-axis theorem
  (I_com = I_pivot - m d^2 about the two axes across the link).  One deliberate change: the published
  tensors of be (11.09, 10.06, 0.591) and df (7.11, 0.629, 6.246) x 1e-4 kg m^2 break the triangle
  inequality (no rigid body has them; pybullet would silently zero them), so their moment about the
  link's own long axis is raised to the smallest admissible value, be 0.591 -> 1.04e-4 and
  df 0.629 -> 0.87e-4.  That changes only the waist inertia M11, by at most 0.7e-4 kg m^2 (about 3 %).
  theta2 = shoulder, theta3 = shoulder + elbow + pi/2 map [1]'s absolute angles to these joints.

  The parallelogram closes the loop: crank_joint and link_c_joint are passive, and their <mimic> tags
  state the loop's constraint (crank = elbow, link_c = -elbow, relative angles), which the simulation
  enforces with pybullet gear constraints and the rigid-body model folds into the 3 actuated joints
  (pipeline/sim/arm.py).

  ESTIMATES (not in [1]): shoulder height 0.08 m above the table; the pen (10 g, 0.035 m, perpendicular
  to the forearm, pointing down when the forearm is horizontal; tip sphere radius 1 mm); the turret's
  mass (irrelevant to the dynamics: its centre of mass is on the waist axis); joint limits; joint
  damping 2e-4 N m s/rad and dry friction 1e-3 N m (the nominal model used by the controllers does
  not know them: part of the model error).  Reflected rotor inertia of the capstan drives is not
  modelled.  Shoulder and elbow turn about -y so that a positive angle raises the link.
-->
<robot name="phantom_premium_1_5_like">
  <link name="base">
    <inertial>
      <origin xyz="0 0 0.01"/>
      <mass value="1.0"/>
      <inertia ixx="1e-3" iyy="1e-3" izz="1e-3" ixy="0" ixz="0" iyz="0"/>
    </inertial>
    <visual><origin xyz="0 0 0.01"/><geometry><box size="0.10 0.10 0.02"/></geometry></visual>
    <collision><origin xyz="0 0 0.01"/><geometry><box size="0.10 0.10 0.02"/></geometry></collision>
  </link>

  <joint name="waist" type="revolute">
    <parent link="base"/>
    <child link="turret"/>
    <origin xyz="0 0 0.02"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.7" upper="1.7" effort="2.0" velocity="20"/>
    <dynamics damping="2e-4" friction="1e-3"/>
  </joint>

  <link name="turret">
    <inertial>
      <origin xyz="0 0 0.04"/>
      <mass value="0.25"/>
      <inertia ixx="11.87e-4" iyy="11.87e-4" izz="11.87e-4" ixy="0" ixz="0" iyz="0"/>
    </inertial>
    <visual><origin xyz="0 0 0.04"/><geometry><cylinder radius="0.03" length="0.08"/></geometry></visual>
  </link>

  <joint name="shoulder" type="revolute">
    <parent link="turret"/>
    <child link="upper_arm"/>
    <origin xyz="0 0 0.06"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-1.2" upper="1.9" effort="2.0" velocity="20"/>
    <dynamics damping="2e-4" friction="1e-3"/>
  </joint>

  <!-- body be: I_com = (Ibezz, Ibexx - m l5^2, Ibeyy - m l5^2) with Ibezz raised to 1.04e-4 -->
  <link name="upper_arm">
    <inertial>
      <origin xyz="-0.0368 0 0"/>
      <mass value="0.2359"/>
      <inertia ixx="1.04e-4" iyy="7.89534784e-4" izz="6.86534784e-4" ixy="0" ixz="0" iyz="0"/>
    </inertial>
    <visual><origin xyz="0.0895 0 0" rpy="0 1.5708 0"/><geometry><cylinder radius="0.005" length="0.251"/></geometry></visual>
    <collision><origin xyz="0.1075 0 0" rpy="0 1.5708 0"/><geometry><cylinder radius="0.005" length="0.195"/></geometry></collision>
  </link>

  <joint name="elbow" type="revolute">
    <parent link="upper_arm"/>
    <child link="forearm"/>
    <origin xyz="0.215 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-2.8" upper="0.5" effort="2.0" velocity="20"/>
    <dynamics damping="2e-4" friction="1e-3"/>
  </joint>

  <!-- body a: I_com = (Iayy, Iaxx, Iazz) -->
  <link name="forearm">
    <inertial>
      <origin xyz="0.085 0 0"/>
      <mass value="0.0202"/>
      <inertia ixx="0.001843e-4" iyy="0.4864e-4" izz="0.4864e-4" ixy="0" ixz="0" iyz="0"/>
    </inertial>
    <visual><origin xyz="0.085 0 0" rpy="0 1.5708 0"/><geometry><cylinder radius="0.004" length="0.170"/></geometry></visual>
    <collision><origin xyz="0.0925 0 0" rpy="0 1.5708 0"/><geometry><cylinder radius="0.004" length="0.145"/></geometry></collision>
  </link>

  <joint name="pen_mount" type="fixed">
    <parent link="forearm"/>
    <child link="pen"/>
    <origin xyz="0.170 0 0"/>
  </joint>

  <link name="pen">
    <inertial>
      <origin xyz="0 0 -0.0175"/>
      <mass value="0.01"/>
      <inertia ixx="1.1e-6" iyy="1.1e-6" izz="1e-8" ixy="0" ixz="0" iyz="0"/>
    </inertial>
    <visual><origin xyz="0 0 -0.0175"/><geometry><cylinder radius="0.003" length="0.035"/></geometry></visual>
    <!-- no collision shape: on the real device the stylus swings in its gimbal; only its tip
         (the sphere of pen_tip) touches the paper and the obstacle -->
  </link>

  <joint name="pen_tip_joint" type="fixed">
    <parent link="pen"/>
    <child link="pen_tip"/>
    <origin xyz="0 0 -0.035"/>
  </joint>

  <link name="pen_tip">
    <inertial>
      <mass value="0.001"/>
      <inertia ixx="1e-9" iyy="1e-9" izz="1e-9" ixy="0" ixz="0" iyz="0"/>
    </inertial>
    <visual><geometry><sphere radius="0.001"/></geometry></visual>
    <collision><geometry><sphere radius="0.001"/></geometry></collision>
  </link>

  <!-- The parallelogram: passive joints, no collision shapes (they stay by the shoulder). -->
  <joint name="crank_joint" type="revolute">
    <parent link="upper_arm"/>
    <child link="crank"/>
    <origin xyz="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-3.1" upper="3.1" effort="0" velocity="50"/>
    <mimic joint="elbow" multiplier="1" offset="0"/>
  </joint>

  <!-- body df: I_com = (Idfyy, Idfxx - m l6^2, Idfzz - m l6^2) with Idfyy raised to 0.87e-4 -->
  <link name="crank">
    <inertial>
      <origin xyz="-0.0527 0 0"/>
      <mass value="0.1906"/>
      <inertia ixx="0.87e-4" iyy="1.81648526e-4" izz="0.95248526e-4" ixy="0" ixz="0" iyz="0"/>
    </inertial>
    <visual><origin xyz="-0.010 0 0" rpy="0 1.5708 0"/><geometry><cylinder radius="0.006" length="0.085"/></geometry></visual>
  </link>

  <joint name="link_c_joint" type="revolute">
    <parent link="crank"/>
    <child link="link_c"/>
    <origin xyz="0.0325 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-3.1" upper="3.1" effort="0" velocity="50"/>
    <mimic joint="elbow" multiplier="-1" offset="0"/>
  </joint>

  <!-- body c: I_com = (Iczz, Icxx, Icyy) -->
  <link name="link_c">
    <inertial>
      <origin xyz="0.1075 0 0"/>
      <mass value="0.0249"/>
      <inertia ixx="0.0051e-4" iyy="0.959e-4" izz="0.959e-4" ixy="0" ixz="0" iyz="0"/>
    </inertial>
    <visual><origin xyz="0.1075 0 0" rpy="0 1.5708 0"/><geometry><cylinder radius="0.003" length="0.215"/></geometry></visual>
  </link>
</robot>
