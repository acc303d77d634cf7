<!-- A floating vehicle with a two-joint arm, written for MuJoCo (radians). -->
<mujoco model="mjcf_vehicle">
  <compiler angle="radian"/>
  <worldbody>
    <body name="vehicle" pos="0 0 1">
      <freejoint/>
      <inertial pos="0.05 0 0" mass="20" diaginertia="1 2 2"/>
      <geom type="box" size="0.4 0.3 0.2" mass="0"/>
      <body name="shoulder" pos="0.4 0 -0.2" euler="0 0.3 0">
        <joint name="s" axis="0 0 1" range="-1.5 1.5"/>
        <geom type="capsule" fromto="0 0 0 0.3 0 0" size="0.03"/>
        <body name="forearm" pos="0.3 0 0" xyaxes="0 1 0 -1 0 0">
          <joint name="e" axis="0 1 0" pos="0 0 0.02" range="-2 2"/>
          <geom type="capsule" fromto="0 0 0 0.25 0 0" size="0.03"/>
        </body>
      </body>
    </body>
  </worldbody>
</mujoco>
