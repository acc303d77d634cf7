<!-- A test arm written for MuJoCo: body orientations by euler, axisangle and quat, joints off
     their bodies' origins, two joints in one body, a slide joint, degrees (MJCF's default). -->
<mujoco model="mjcf_arm">
  <compiler angle="degree"/>
  <default><joint damping="0.1"/><geom type="capsule" size="0.03"/></default>
  <worldbody>
    <body name="base" pos="0.1 -0.2 0.3" euler="10 -20 30">
      <geom fromto="0 0 0 0 0 0.1"/>
      <body name="link1" pos="0 0 0.15" axisangle="0 0 1 45">
        <joint name="j1" type="hinge" axis="0 0 1" range="-170 170"/>
        <geom fromto="0 0 0 0.3 0 0"/>
        <body name="link2" pos="0.3 0 0" quat="0.9238795 0 0.3826834 0">
          <joint name="j2a" type="hinge" axis="0 1 0" pos="0.02 0 0" range="-90 90"/>
          <joint name="j2b" type="hinge" axis="1 0 0" pos="0 0.01 0"/>
          <geom fromto="0 0 0 0.25 0 0"/>
          <body name="link3" pos="0.25 0 0">
            <joint name="j3" type="slide" axis="1 0 0" range="0 0.2"/>
            <geom fromto="0 0 0 0.1 0 0"/>
            <body name="tool" pos="0.12 0.01 -0.02" euler="0 90 0">
              <joint name="j4" type="hinge" axis="0.6 0 0.8" pos="0 0 0.03"/>
              <geom type="sphere" size="0.02"/>
              <site name="tcp" pos="0 0 0.05"/>
            </body>
          </body>
        </body>
      </body>
    </body>
  </worldbody>
</mujoco>
