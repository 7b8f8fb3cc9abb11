<mujoco model="orange">
  <!-- Orange, 7.4 cm across, 0.15 kg. -->
  <compiler angle="radian"/>

  <default>
    <default class="orange">
      <default class="visual">
        <geom contype="0" conaffinity="0" group="2" density="0"/>
      </default>
      <default class="collision">
        <geom group="3" condim="6" friction="1 0.01 0.001"/>
      </default>
    </default>
  </default>

  <asset>
    <material name="orange_skin" rgba="1 0.55 0.05 1"/>
    <material name="orange_navel" rgba="0.5 0.55 0.1 1"/>
  </asset>

  <worldbody>
    <body name="orange" childclass="orange">
      <geom name="orange_flesh_visual" class="visual" type="sphere" size="0.037" pos="0 0 0.037" material="orange_skin"/>
      <geom name="orange_flesh" class="collision" type="sphere" size="0.037" pos="0 0 0.037" mass="0.15"/>
      <geom name="orange_navel" class="visual" type="sphere" size="0.005" pos="0 0 0.072" material="orange_navel"/>
    </body>
  </worldbody>
</mujoco>
