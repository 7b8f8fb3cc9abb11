<mujoco model="block">
  <!-- Wooden toy block, 4.5 cm cube, 0.06 kg (colour via attach_prop rgba). -->
  <compiler angle="radian"/>

  <default>
    <default class="block">
      <default class="visual">
        <geom contype="0" conaffinity="0" group="2" density="0"/>
      </default>
      <default class="collision">
        <geom group="3" condim="4"/>
      </default>
    </default>
  </default>

  <asset>
    <material name="block_paint" rgba="0.85 0.2 0.2 1"/>
  </asset>

  <worldbody>
    <body name="block" childclass="block">
      <geom name="block_cube_visual" class="visual" type="box" size="0.0225 0.0225 0.0225" pos="0 0 0.0225" material="block_paint"/>
      <geom name="block_cube" class="collision" type="box" size="0.0225 0.0225 0.0225" pos="0 0 0.0225" mass="0.06"/>
      <site name="block_top" type="sphere" pos="0 0 0.045" size="0.004" rgba="0.2 0.9 0.2 0.3" group="4"/>
    </body>
  </worldbody>
</mujoco>
