<mujoco model="chair">
  <!-- Dining chair, seat 0.42 x 0.42 m at 0.45 m, curved backrest on the -x side, ~5 kg. Felt feet (friction 0.25) so it slides when pushed. -->
  <compiler angle="radian"/>

  <default>
    <default class="chair">
      <default class="visual">
        <geom contype="0" conaffinity="0" group="2" density="0"/>
      </default>
      <default class="collision">
        <geom group="3"/>
      </default>
    </default>
  </default>

  <asset>
    <material name="chair_wood" rgba="0.55 0.35 0.22 1"/>
    <material name="chair_leg" rgba="0.35 0.22 0.14 1"/>
  </asset>

  <worldbody>
    <body name="chair" childclass="chair">
      <geom name="chair_seat_visual" class="visual" type="box" size="0.21 0.21 0.015" pos="0 0 0.435" material="chair_wood"/>
      <geom name="chair_seat" class="collision" type="box" size="0.21 0.21 0.015" pos="0 0 0.435" mass="2.2"/>
      <geom name="chair_leg0_visual" class="visual" type="box" size="0.015 0.015 0.21" pos="0.185 0.185 0.21" material="chair_leg"/>
      <geom name="chair_leg0" class="collision" type="box" size="0.015 0.015 0.21" pos="0.185 0.185 0.21" mass="0.35" priority="1" friction="0.25 0.005 0.0001"/>
      <geom name="chair_leg1_visual" class="visual" type="box" size="0.015 0.015 0.21" pos="0.185 -0.185 0.21" material="chair_leg"/>
      <geom name="chair_leg1" class="collision" type="box" size="0.015 0.015 0.21" pos="0.185 -0.185 0.21" mass="0.35" priority="1" friction="0.25 0.005 0.0001"/>
      <geom name="chair_leg2_visual" class="visual" type="box" size="0.015 0.015 0.21" pos="-0.185 0.185 0.21" material="chair_leg"/>
      <geom name="chair_leg2" class="collision" type="box" size="0.015 0.015 0.21" pos="-0.185 0.185 0.21" mass="0.35" priority="1" friction="0.25 0.005 0.0001"/>
      <geom name="chair_leg3_visual" class="visual" type="box" size="0.015 0.015 0.21" pos="-0.185 -0.185 0.21" material="chair_leg"/>
      <geom name="chair_leg3" class="collision" type="box" size="0.015 0.015 0.21" pos="-0.185 -0.185 0.21" mass="0.35" priority="1" friction="0.25 0.005 0.0001"/>
      <geom name="chair_post0_visual" class="visual" type="cylinder" size="0.013" fromto="-0.155 0.185 0.45 -0.165 0.185 0.87" material="chair_leg"/>
      <geom name="chair_post0" class="collision" type="cylinder" size="0.013" fromto="-0.155 0.185 0.45 -0.165 0.185 0.87" mass="0.2"/>
      <geom name="chair_post1_visual" class="visual" type="cylinder" size="0.013" fromto="-0.155 -0.185 0.45 -0.165 -0.185 0.87" material="chair_leg"/>
      <geom name="chair_post1" class="collision" type="cylinder" size="0.013" fromto="-0.155 -0.185 0.45 -0.165 -0.185 0.87" mass="0.2"/>
      <geom name="chair_back0_visual" class="visual" type="box" size="0.01 0.0425 0.11" pos="-0.1867 -0.1491 0.75" quat="0.9751 0.0087 -0.039 0.2181" material="chair_wood"/>
      <geom name="chair_back0" class="collision" type="box" size="0.01 0.0425 0.11" pos="-0.1867 -0.1491 0.75" quat="0.9751 0.0087 -0.039 0.2181" mass="0.2"/>
      <geom name="chair_back1_visual" class="visual" type="box" size="0.01 0.0425 0.11" pos="-0.2116 -0.0764 0.75" quat="0.9932 0.0044 -0.0397 0.1097" material="chair_wood"/>
      <geom name="chair_back1" class="collision" type="box" size="0.01 0.0425 0.11" pos="-0.2116 -0.0764 0.75" quat="0.9932 0.0044 -0.0397 0.1097" mass="0.2"/>
      <geom name="chair_back2_visual" class="visual" type="box" size="0.01 0.0425 0.11" pos="-0.22 0 0.75" quat="0.9992 0 -0.04 0" material="chair_wood"/>
      <geom name="chair_back2" class="collision" type="box" size="0.01 0.0425 0.11" pos="-0.22 0 0.75" quat="0.9992 0 -0.04 0" mass="0.2"/>
      <geom name="chair_back3_visual" class="visual" type="box" size="0.01 0.0425 0.11" pos="-0.2116 0.0764 0.75" quat="0.9932 -0.0044 -0.0397 -0.1097" material="chair_wood"/>
      <geom name="chair_back3" class="collision" type="box" size="0.01 0.0425 0.11" pos="-0.2116 0.0764 0.75" quat="0.9932 -0.0044 -0.0397 -0.1097" mass="0.2"/>
      <geom name="chair_back4_visual" class="visual" type="box" size="0.01 0.0425 0.11" pos="-0.1867 0.1491 0.75" quat="0.9751 -0.0087 -0.039 -0.2181" material="chair_wood"/>
      <geom name="chair_back4" class="collision" type="box" size="0.01 0.0425 0.11" pos="-0.1867 0.1491 0.75" quat="0.9751 -0.0087 -0.039 -0.2181" mass="0.2"/>
      <site name="chair_seat" type="box" pos="0 0 0.455" size="0.2 0.2 0.005" rgba="0.2 0.9 0.2 0.3" group="4"/>
      <site name="chair_push" type="sphere" pos="-0.2 0 0.75" size="0.02" rgba="0.2 0.9 0.2 0.3" group="4"/>
    </body>
  </worldbody>
</mujoco>
