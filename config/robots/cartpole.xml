<!-- The cart-pole of cartpole.toml for MuJoCo (amc-sim --engine mujoco): a
     cart on a frictionless rail (slide joint along world x), a point mass at
     the end of a massless pole (hinge at the cart). The model's angle th is
     0 hanging down and grows counter-clockwise seen from -y (the tip at
     (p + l sin th, -l cos th)): the hinge axis is -y. MuJoCo needs a positive
     inertia for every body: the point mass gets 1e-12 kg m^2 about its centre
     (m_p l^2 = 0.025 kg m^2 about the hinge). -->
<mujoco model="cartpole">
  <compiler angle="radian" autolimits="true"/>
  <!-- No contacts: RK4 at 1 kHz, one step per amc-sim step. -->
  <option timestep="0.001" gravity="0 0 -9.81" integrator="RK4"/>
  <worldbody>
    <light pos="0 0 4" dir="0 0 -1"/>
    <geom name="rail" type="box" pos="0 0 -0.05" size="5 0.02 0.01" contype="0" conaffinity="0" rgba="0.5 0.5 0.5 1"/>
    <body name="cart" pos="0 0 0">
      <joint name="cart" type="slide" axis="1 0 0"/>
      <!-- m_c -->
      <inertial pos="0 0 0" mass="1.0" diaginertia="0.01 0.01 0.01"/>
      <geom type="box" size="0.1 0.06 0.04" contype="0" conaffinity="0" rgba="0.3 0.4 0.8 1"/>
      <body name="pole" pos="0 0 0">
        <joint name="pole" type="hinge" axis="0 -1 0"/>
        <!-- m_p at l = 0.5 m -->
        <inertial pos="0 0 -0.5" mass="0.1" diaginertia="1e-12 1e-12 1e-12"/>
        <geom type="capsule" fromto="0 0 0 0 0 -0.5" size="0.01" contype="0" conaffinity="0" rgba="0.8 0.6 0.2 1"/>
      </body>
    </body>
  </worldbody>
  <actuator>
    <motor name="force" joint="cart" gear="1"/>
  </actuator>
</mujoco>
