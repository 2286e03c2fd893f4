<!-- The 7-joint arm of fixtures/robots/lbr7.urdf for MuJoCo, written for vfc
     from the same published kinematic parameters (KUKA LBR iiwa 7 R800: base
     to shoulder 0.340 m, shoulder to elbow 0.400 m, elbow to wrist 0.400 m,
     wrist to flange 0.126 m; axes z, y, z, -y, z, y, z; limits
     +-170/120/170/120/170/120/175 deg), plus the straight 10 cm tool. Link
     masses and inertias follow the robot's datasheet total (about 24 kg)
     split along the arm; joints have viscous damping and rotor armature,
     gravity is compensated (as the robot's own controller does), and stiff,
     overdamped position actuators (proportional and derivative gains) hold
     each joint's target. A table whose top is at
     z = 0.09 m stands under the tool; only the tool touches anything. -->
<mujoco model="lbr7">
  <compiler angle="radian" autolimits="true"/>
  <option timestep="0.0005" integrator="implicitfast" gravity="0 0 -9.81"/>
  <default>
    <joint damping="2" armature="0.05"/>
    <geom contype="0" conaffinity="0" rgba="0.9 0.5 0.1 1"/>
    <position kp="200000" kv="3000"/>
  </default>
  <worldbody>
    <light pos="0 0 3" dir="0 0 -1"/>
    <geom name="floor" type="plane" size="2 2 0.01" rgba="0.8 0.8 0.8 1"/>
    <body name="table" pos="0.55 0 0.045">
      <geom name="table_top" type="box" size="0.3 0.4 0.045" contype="1" conaffinity="1" rgba="0.6 0.4 0.2 1"/>
    </body>
    <body name="base">
      <geom type="cylinder" size="0.07 0.075" pos="0 0 0.075"/>
      <body name="link1" pos="0 0 0.15" gravcomp="1">
        <joint name="a1" axis="0 0 1" range="-2.967060 2.967060"/>
        <inertial pos="0 -0.03 0.12" mass="3.4" diaginertia="0.02 0.02 0.007"/>
        <geom type="capsule" fromto="0 0 0 0 0 0.19" size="0.06"/>
        <body name="link2" pos="0 0 0.19" gravcomp="1">
          <joint name="a2" axis="0 1 0" range="-2.094395 2.094395"/>
          <inertial pos="0 0.03 0.1" mass="3.4" diaginertia="0.02 0.02 0.007"/>
          <geom type="capsule" fromto="0 0 0 0 0 0.21" size="0.06"/>
          <body name="link3" pos="0 0 0.21" gravcomp="1">
            <joint name="a3" axis="0 0 1" range="-2.967060 2.967060"/>
            <inertial pos="0 0.03 0.13" mass="3.2" diaginertia="0.018 0.018 0.006"/>
            <geom type="capsule" fromto="0 0 0 0 0 0.19" size="0.055"/>
            <body name="link4" pos="0 0 0.19" gravcomp="1">
              <joint name="a4" axis="0 -1 0" range="-2.094395 2.094395"/>
              <inertial pos="0 -0.03 0.09" mass="2.8" diaginertia="0.012 0.012 0.005"/>
              <geom type="capsule" fromto="0 0 0 0 0 0.21" size="0.055"/>
              <body name="link5" pos="0 0 0.21" gravcomp="1">
                <joint name="a5" axis="0 0 1" range="-2.967060 2.967060"/>
                <inertial pos="0 -0.02 0.1" mass="2.1" diaginertia="0.009 0.009 0.003"/>
                <geom type="capsule" fromto="0 0 0 0 0 0.19" size="0.05"/>
                <body name="link6" pos="0 0 0.19" gravcomp="1">
                  <joint name="a6" axis="0 1 0" range="-2.094395 2.094395"/>
                  <inertial pos="0 0.01 0.03" mass="1.7" diaginertia="0.004 0.004 0.003"/>
                  <geom type="capsule" fromto="0 0 0 0 0 0.081" size="0.045"/>
                  <body name="link7" pos="0 0 0.081" gravcomp="1">
                    <joint name="a7" axis="0 0 1" range="-3.054326 3.054326"/>
                    <inertial pos="0 0 0.08" mass="0.9" diaginertia="0.002 0.002 0.001"/>
                    <geom type="cylinder" fromto="0 0 0 0 0 0.045" size="0.04"/>
                    <geom name="tool" type="capsule" fromto="0 0 0.045 0 0 0.137" size="0.008" contype="1" conaffinity="1" rgba="0.2 0.2 0.2 1"/>
                    <site name="tool" pos="0 0 0.145" size="0.005"/>
                  </body>
                </body>
              </body>
            </body>
          </body>
        </body>
      </body>
    </body>
  </worldbody>
  <actuator>
    <position name="a1" joint="a1"/>
    <position name="a2" joint="a2"/>
    <position name="a3" joint="a3"/>
    <position name="a4" joint="a4" kp="100000" kv="1500"/>
    <position name="a5" joint="a5" kp="30000" kv="400"/>
    <position name="a6" joint="a6" kp="30000" kv="400"/>
    <position name="a7" joint="a7" kp="15000" kv="200"/>
  </actuator>
</mujoco>
