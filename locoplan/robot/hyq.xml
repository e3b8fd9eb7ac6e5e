<!-- HyQ, generated from hyq.urdf (hyq-description, Apache-2.0) by
     locoplan/robot/urdf_to_mjcf.py: do not edit by hand. Masses, inertias, joint frames, axes
     and limits are the URDF's; collision shapes are primitives (meshes not included). -->
<mujoco model="hyq">
  <compiler angle="radian" inertiafromgeom="false" autolimits="true"/>
  <option timestep="0.001" integrator="implicitfast"/>
  <default>
    <joint damping="0.5" limited="true"/>
    <!-- No friction here: the scene gives the terrain geom the highest priority, so every
         contact takes the terrain's friction (sim.friction, locoplan/terrain/scene.py). -->
    <geom contype="0" conaffinity="1" condim="3" rgba="0.6 0.6 0.65 1"/>
    <default class="leg"><geom rgba="0.3 0.3 0.35 1"/></default>
    <default class="foot"><geom rgba="0.1 0.1 0.1 1"/></default>
    <motor ctrllimited="true"/>
  </default>
  <worldbody>
    <body name="trunk" pos="0 0 0.6">
      <freejoint name="floating_base"/>
      <inertial pos="-0.0004 -5.36e-05 0.003553" mass="59.1" fullinertia="1.5725937 8.5015928 9.1954911 0.028375 -0.203139 -0.004462"/>
      <geom name="trunk" type="box" size="0.4 0.14 0.08"/>
      <site name="imu" pos="0 0 0" size="0.01"/>
      <body name="lf_hipassembly" pos="0.3735 0.207 0" quat="-7.312301077e-14 -0.7071067812 -7.312301077e-14 0.7071067812">
        <inertial pos="0.04263 0 0.16931" mass="2.93" fullinertia="0.05071 0.05486 0.00571 -4e-05 -0.00159 -5e-05"/>
        <joint name="lf_haa_joint" type="hinge" axis="0 0 1" range="-1.221730476 0.436332313"/>
        <body name="lf_upperleg" pos="0.08 0 0" quat="0.7071067812 0.7071067812 0 0">
          <inertial pos="0.15074 -0.02625 0" mass="2.638" fullinertia="0.00368 0.02719 0.02811 -0.00302 0.0001 2e-05"/>
          <joint name="lf_hfe_joint" type="hinge" axis="0 0 1" range="-0.872664626 1.221730476"/>
          <geom name="lf_thigh" class="leg" type="capsule" fromto="0.05 0 0 0.33 0 0" size="0.04"/>
          <body name="lf_lowerleg" pos="0.35 0 0" quat="1 0 0 0">
            <inertial pos="0.1254 4e-05 -0.0001" mass="0.881" fullinertia="0.00047 0.01256 0.01233 6e-05 -1e-05 -0"/>
            <joint name="lf_kfe_joint" type="hinge" axis="0 0 1" range="-2.443460953 -0.3490658504"/>
            <geom name="lf_shank" class="leg" type="capsule" fromto="0.03 0 0 0.29 0 0" size="0.02"/>
            <site name="lf_foot" pos="0.346 0 0" size="0.01"/>
            <geom name="lf_foot" class="foot" type="sphere" pos="0.346 0 0" size="0.02175"/>
          </body>
        </body>
      </body>
      <body name="rf_hipassembly" pos="0.3735 -0.207 0" quat="0.7071067812 0 0.7071067812 0">
        <inertial pos="0.04263 -0 -0.16931" mass="2.93" fullinertia="0.05071 0.05486 0.00571 4e-05 0.00159 -5e-05"/>
        <joint name="rf_haa_joint" type="hinge" axis="0 0 1" range="-1.221730476 0.436332313"/>
        <body name="rf_upperleg" pos="0.08 0 0" quat="0.7071067812 -0.7071067812 0 0">
          <inertial pos="0.15074 -0.02625 0" mass="2.638" fullinertia="0.00368 0.02719 0.02811 -0.00302 0.0001 2e-05"/>
          <joint name="rf_hfe_joint" type="hinge" axis="0 0 1" range="-0.872664626 1.221730476"/>
          <geom name="rf_thigh" class="leg" type="capsule" fromto="0.05 0 0 0.33 0 0" size="0.04"/>
          <body name="rf_lowerleg" pos="0.35 0 0" quat="1 0 0 0">
            <inertial pos="0.1254 4e-05 -0.0001" mass="0.881" fullinertia="0.00047 0.01256 0.01233 6e-05 -1e-05 -0"/>
            <joint name="rf_kfe_joint" type="hinge" axis="0 0 1" range="-2.443460953 -0.3490658504"/>
            <geom name="rf_shank" class="leg" type="capsule" fromto="0.03 0 0 0.29 0 0" size="0.02"/>
            <site name="rf_foot" pos="0.346 0 0" size="0.01"/>
            <geom name="rf_foot" class="foot" type="sphere" pos="0.346 0 0" size="0.02175"/>
          </body>
        </body>
      </body>
      <body name="lh_hipassembly" pos="-0.3735 0.207 0" quat="-7.312301077e-14 -0.7071067812 -7.312301077e-14 0.7071067812">
        <inertial pos="0.04263 -0 -0.16931" mass="2.93" fullinertia="0.05071 0.05486 0.00571 4e-05 0.00159 -5e-05"/>
        <joint name="lh_haa_joint" type="hinge" axis="0 0 1" range="-1.221730476 0.436332313"/>
        <body name="lh_upperleg" pos="0.08 0 0" quat="0.7071067812 0.7071067812 0 0">
          <inertial pos="0.15074 0.02625 0" mass="2.638" fullinertia="0.00368 0.02719 0.02811 0.00302 -0.0001 2e-05"/>
          <joint name="lh_hfe_joint" type="hinge" axis="0 0 1" range="-1.221730476 0.872664626"/>
          <geom name="lh_thigh" class="leg" type="capsule" fromto="0.05 0 0 0.33 0 0" size="0.04"/>
          <body name="lh_lowerleg" pos="0.35 0 0" quat="1 0 0 0">
            <inertial pos="0.1254 -4e-05 0.0001" mass="0.881" fullinertia="0.00047 0.01256 0.01233 -6e-05 1e-05 -0"/>
            <joint name="lh_kfe_joint" type="hinge" axis="0 0 1" range="0.3490658504 2.443460953"/>
            <geom name="lh_shank" class="leg" type="capsule" fromto="0.03 0 0 0.29 0 0" size="0.02"/>
            <site name="lh_foot" pos="0.346 0 0" size="0.01"/>
            <geom name="lh_foot" class="foot" type="sphere" pos="0.346 0 0" size="0.02175"/>
          </body>
        </body>
      </body>
      <body name="rh_hipassembly" pos="-0.3735 -0.207 0" quat="0.7071067812 0 0.7071067812 0">
        <inertial pos="0.04263 0 0.16931" mass="2.93" fullinertia="0.05071 0.05486 0.00571 -4e-05 -0.00159 -5e-05"/>
        <joint name="rh_haa_joint" type="hinge" axis="0 0 1" range="-1.221730476 0.436332313"/>
        <body name="rh_upperleg" pos="0.08 0 0" quat="0.7071067812 -0.7071067812 0 0">
          <inertial pos="0.15074 0.02625 0" mass="2.638" fullinertia="0.00368 0.02719 0.02811 0.00302 -0.0001 2e-05"/>
          <joint name="rh_hfe_joint" type="hinge" axis="0 0 1" range="-1.221730476 0.872664626"/>
          <geom name="rh_thigh" class="leg" type="capsule" fromto="0.05 0 0 0.33 0 0" size="0.04"/>
          <body name="rh_lowerleg" pos="0.35 0 0" quat="1 0 0 0">
            <inertial pos="0.1254 -4e-05 0.0001" mass="0.881" fullinertia="0.00047 0.01256 0.01233 -6e-05 1e-05 -0"/>
            <joint name="rh_kfe_joint" type="hinge" axis="0 0 1" range="0.3490658504 2.443460953"/>
            <geom name="rh_shank" class="leg" type="capsule" fromto="0.03 0 0 0.29 0 0" size="0.02"/>
            <site name="rh_foot" pos="0.346 0 0" size="0.01"/>
            <geom name="rh_foot" class="foot" type="sphere" pos="0.346 0 0" size="0.02175"/>
          </body>
        </body>
      </body>
    </body>
  </worldbody>
  <actuator>
    <motor name="lf_haa" joint="lf_haa_joint" ctrlrange="-150 150"/>
    <motor name="lf_hfe" joint="lf_hfe_joint" ctrlrange="-150 150"/>
    <motor name="lf_kfe" joint="lf_kfe_joint" ctrlrange="-150 150"/>
    <motor name="rf_haa" joint="rf_haa_joint" ctrlrange="-150 150"/>
    <motor name="rf_hfe" joint="rf_hfe_joint" ctrlrange="-150 150"/>
    <motor name="rf_kfe" joint="rf_kfe_joint" ctrlrange="-150 150"/>
    <motor name="lh_haa" joint="lh_haa_joint" ctrlrange="-150 150"/>
    <motor name="lh_hfe" joint="lh_hfe_joint" ctrlrange="-150 150"/>
    <motor name="lh_kfe" joint="lh_kfe_joint" ctrlrange="-150 150"/>
    <motor name="rh_haa" joint="rh_haa_joint" ctrlrange="-150 150"/>
    <motor name="rh_hfe" joint="rh_hfe_joint" ctrlrange="-150 150"/>
    <motor name="rh_kfe" joint="rh_kfe_joint" ctrlrange="-150 150"/>
  </actuator>
</mujoco>
