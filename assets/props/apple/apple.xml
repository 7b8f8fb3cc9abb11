<mujoco model="apple">
  <!-- Apple, 8 cm across, 0.18 kg. -->
  <compiler angle="radian"/>

  <default>
    <default class="apple">
      <default class="visual">
        <geom contype="0" conaffinity="0" group="2" density="0"/>
      </default>
      <default class="collision">
        <geom group="3" condim="6" friction="1 0.01 0.001"/>
      </default>
    </default>
  </default>

  <asset>
    <material name="apple_skin" rgba="0.8 0.1 0.1 1"/>
    <material name="apple_stem" rgba="0.35 0.22 0.1 1"/>
  </asset>

  <worldbody>
    <body name="apple" childclass="apple">
      <geom name="apple_flesh_visual" class="visual" type="ellipsoid" size="0.04 0.04 0.037" pos="0 0 0.037" material="apple_skin"/>
      <geom name="apple_flesh" class="collision" type="ellipsoid" size="0.04 0.04 0.037" pos="0 0 0.037" mass="0.18"/>
      <geom name="apple_stem" class="visual" type="cylinder" size="0.003 0.008" pos="0 0 0.078" material="apple_stem"/>
    </body>
  </worldbody>
</mujoco>
