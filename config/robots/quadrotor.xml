<!-- The planar quadrotor of quadrotor.toml for MuJoCo (amc-sim --engine
     mujoco): one rigid body moving in the world x-z plane (slide joints along
     x and z, a hinge for the pitch th), two rotors at +-l along the body x
     axis thrusting along the body z axis. th grows counter-clockwise seen
     from -y (th > 0 tips the thrust towards -x): the hinge axis is -y. Only
     the inertia about that axis acts; the other two are given the same value. -->
<mujoco model="quadrotor">
  <compiler angle="radian" autolimits="true"/>
  <!-- No contacts (no floor to land on): RK4 at 1 kHz. -->
  <option timestep="0.001" gravity="0 0 -9.81" integrator="RK4"/>
  <worldbody>
    <light pos="0 0 4" dir="0 0 -1"/>
    <body name="body" pos="0 0 0">
      <joint name="x" type="slide" axis="1 0 0"/>
      <joint name="z" type="slide" axis="0 0 1"/>
      <joint name="pitch" type="hinge" axis="0 -1 0"/>
      <!-- m, I -->
      <inertial pos="0 0 0" mass="0.5" diaginertia="0.005 0.005 0.005"/>
      <geom type="box" size="0.15 0.03 0.01" contype="0" conaffinity="0" rgba="0.3 0.3 0.3 1"/>
      <!-- rotor 1 on the body's +x side, rotor 2 on its -x side (l = 0.15 m) -->
      <site name="rotor_1" pos="0.15 0 0"/>
      <site name="rotor_2" pos="-0.15 0 0"/>
    </body>
  </worldbody>
  <actuator>
    <general name="thrust_1" site="rotor_1" gear="0 0 1 0 0 0"/>
    <general name="thrust_2" site="rotor_2" gear="0 0 1 0 0 0"/>
  </actuator>
</mujoco>
