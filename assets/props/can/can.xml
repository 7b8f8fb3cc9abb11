<mujoco model="can">
  <!-- Soda can, 6.6 cm across x 12.2 cm, 0.25 kg (part full). -->
  <compiler angle="radian"/>

  <default>
    <default class="can">
      <default class="visual">
        <geom contype="0" conaffinity="0" group="2" density="0"/>
      </default>
      <default class="collision">
        <geom group="3" condim="4"/>
      </default>
    </default>
  </default>

  <asset>
    <material name="can_paint" rgba="0.8 0.1 0.15 1"/>
    <material name="can_metal" rgba="0.8 0.8 0.82 1"/>
    <material name="can_band" rgba="0.95 0.95 0.95 1"/>
  </asset>

  <worldbody>
    <body name="can" childclass="can">
      <geom name="can_body_visual" class="visual" type="cylinder" size="0.033 0.061" pos="0 0 0.061" material="can_paint"/>
      <geom name="can_body" class="collision" type="cylinder" size="0.033 0.061" pos="0 0 0.061" mass="0.25"/>
      <geom name="can_top" class="visual" type="cylinder" size="0.029 0.0015" pos="0 0 0.1225" material="can_metal"/>
      <geom name="can_band" class="visual" type="cylinder" size="0.0332 0.012" pos="0 0 0.07" material="can_band"/>
    </body>
  </worldbody>
</mujoco>
