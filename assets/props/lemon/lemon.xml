<mujoco model="lemon">
  <!-- Lemon, 7.4 cm long (x) x 5.4 cm, 0.1 kg. -->
  <compiler angle="radian"/>

  <default>
    <default class="lemon">
      <default class="visual">
        <geom contype="0" conaffinity="0" group="2" density="0"/>
      </default>
      <default class="collision">
        <geom group="3" condim="6" friction="1 0.01 0.001"/>
      </default>
    </default>
  </default>

  <asset>
    <material name="lemon_skin" rgba="0.98 0.88 0.15 1"/>
  </asset>

  <worldbody>
    <body name="lemon" childclass="lemon">
      <geom name="lemon_flesh_visual" class="visual" type="ellipsoid" size="0.037 0.027 0.027" pos="0 0 0.027" material="lemon_skin"/>
      <geom name="lemon_flesh" class="collision" type="ellipsoid" size="0.037 0.027 0.027" pos="0 0 0.027" mass="0.1"/>
      <geom name="lemon_tip0" class="visual" type="sphere" size="0.008" pos="-0.036 0 0.027" material="lemon_skin"/>
      <geom name="lemon_tip1" class="visual" type="sphere" size="0.008" pos="0.036 0 0.027" material="lemon_skin"/>
    </body>
  </worldbody>
</mujoco>
