<mujoco model="bottle">
  <!-- Water bottle, 6.6 cm across x 21 cm, 0.29 kg (half full). -->
  <compiler angle="radian"/>

  <default>
    <default class="bottle">
      <default class="visual">
        <geom contype="0" conaffinity="0" group="2" density="0"/>
      </default>
      <default class="collision">
        <geom group="3" condim="4"/>
      </default>
    </default>
  </default>

  <asset>
    <material name="bottle_plastic" rgba="0.65 0.85 0.95 0.9"/>
    <material name="bottle_cap" rgba="0.1 0.3 0.8 1"/>
    <material name="bottle_label" rgba="0.2 0.55 0.85 1"/>
  </asset>

  <worldbody>
    <body name="bottle" childclass="bottle">
      <geom name="bottle_body_visual" class="visual" type="cylinder" size="0.033 0.075" pos="0 0 0.075" material="bottle_plastic"/>
      <geom name="bottle_body" class="collision" type="cylinder" size="0.033 0.075" pos="0 0 0.075" mass="0.26"/>
      <geom name="bottle_shoulder_visual" class="visual" type="cylinder" size="0.024 0.012" pos="0 0 0.162" material="bottle_plastic"/>
      <geom name="bottle_shoulder" class="collision" type="cylinder" size="0.024 0.012" pos="0 0 0.162" mass="0.01"/>
      <geom name="bottle_neck_visual" class="visual" type="cylinder" size="0.014 0.015" pos="0 0 0.185" material="bottle_plastic"/>
      <geom name="bottle_neck" class="collision" type="cylinder" size="0.014 0.015" pos="0 0 0.185" mass="0.01"/>
      <geom name="bottle_cap_visual" class="visual" type="cylinder" size="0.015 0.008" pos="0 0 0.206" material="bottle_cap"/>
      <geom name="bottle_cap" class="collision" type="cylinder" size="0.015 0.008" pos="0 0 0.206" mass="0.005"/>
      <geom name="bottle_label" class="visual" type="cylinder" size="0.0332 0.025" pos="0 0 0.08" material="bottle_label"/>
    </body>
  </worldbody>
</mujoco>
