<mujoco model="snack_box">
  <!-- Snack (cracker) box, 5 (x) x 11 (y) x 16 (z) cm, 0.15 kg. -->
  <compiler angle="radian"/>

  <default>
    <default class="snack_box">
      <default class="visual">
        <geom contype="0" conaffinity="0" group="2" density="0"/>
      </default>
      <default class="collision">
        <geom group="3" condim="4"/>
      </default>
    </default>
  </default>

  <asset>
    <material name="snack_box_print" rgba="0.95 0.75 0.15 1"/>
    <material name="snack_box_label" rgba="0.75 0.15 0.1 1"/>
  </asset>

  <worldbody>
    <body name="snack_box" childclass="snack_box">
      <geom name="snack_box_box_visual" class="visual" type="box" size="0.025 0.055 0.08" pos="0 0 0.08" material="snack_box_print"/>
      <geom name="snack_box_box" class="collision" type="box" size="0.025 0.055 0.08" pos="0 0 0.08" mass="0.15"/>
      <geom name="snack_box_label" class="visual" type="box" size="0.0252 0.04 0.03" pos="0 0 0.09" material="snack_box_label"/>
    </body>
  </worldbody>
</mujoco>
