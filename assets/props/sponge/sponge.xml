<mujoco model="sponge">
  <!-- Kitchen sponge, 10 x 6.5 x 3 cm (green scouring layer on top), 0.02 kg. -->
  <compiler angle="radian"/>

  <default>
    <default class="sponge">
      <default class="visual">
        <geom contype="0" conaffinity="0" group="2" density="0"/>
      </default>
      <default class="collision">
        <geom group="3" condim="4"/>
      </default>
    </default>
  </default>

  <asset>
    <material name="sponge_foam" rgba="0.98 0.85 0.3 1"/>
    <material name="sponge_scour" rgba="0.15 0.55 0.25 1"/>
  </asset>

  <worldbody>
    <body name="sponge" childclass="sponge">
      <geom name="sponge_foam_visual" class="visual" type="box" size="0.05 0.0325 0.0115" pos="0 0 0.0115" material="sponge_foam"/>
      <geom name="sponge_foam" class="collision" type="box" size="0.05 0.0325 0.0115" pos="0 0 0.0115" mass="0.015"/>
      <geom name="sponge_scour_visual" class="visual" type="box" size="0.05 0.0325 0.0035" pos="0 0 0.0265" material="sponge_scour"/>
      <geom name="sponge_scour" class="collision" type="box" size="0.05 0.0325 0.0035" pos="0 0 0.0265" mass="0.005"/>
    </body>
  </worldbody>
</mujoco>
