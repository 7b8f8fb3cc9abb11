<mujoco model="cup">
  <!-- Plastic cup, 8 cm tall, 5 cm bottom and 7 cm top diameter, hollow (14 thin wall boxes around a bottom disk) so cups nest. 0.027 kg. -->
  <compiler angle="radian"/>

  <default>
    <default class="cup">
      <default class="visual">
        <geom contype="0" conaffinity="0" group="2" density="0"/>
      </default>
      <default class="collision">
        <geom group="3" condim="4"/>
      </default>
    </default>
  </default>

  <asset>
    <material name="cup_paper" rgba="0.35 0.6 0.95 1"/>
    <material name="cup_band" rgba="0.95 0.95 0.95 1"/>
  </asset>

  <worldbody>
    <body name="cup" childclass="cup">
      <geom name="cup_bottom_visual" class="visual" type="cylinder" size="0.025 0.0015" pos="0 0 0.0015" material="cup_paper"/>
      <geom name="cup_bottom" class="collision" type="cylinder" size="0.025 0.0015" pos="0 0 0.0015" mass="0.006"/>
      <geom name="cup_wall0_visual" class="visual" type="box" size="0.0008 0.007 0.0403" pos="0.0292 0 0.04" quat="0.9981 0 0.0621 0" material="cup_paper"/>
      <geom name="cup_wall0" class="collision" type="box" size="0.0008 0.007 0.0403" pos="0.0292 0 0.04" quat="0.9981 0 0.0621 0" mass="0.0015"/>
      <geom name="cup_wall1_visual" class="visual" type="box" size="0.0008 0.007 0.0403" pos="0.0263 0.0127 0.04" quat="0.973 -0.0138 0.0606 0.2221" material="cup_paper"/>
      <geom name="cup_wall1" class="collision" type="box" size="0.0008 0.007 0.0403" pos="0.0263 0.0127 0.04" quat="0.973 -0.0138 0.0606 0.2221" mass="0.0015"/>
      <geom name="cup_wall2_visual" class="visual" type="box" size="0.0008 0.007 0.0403" pos="0.0182 0.0229 0.04" quat="0.8992 -0.027 0.056 0.433" material="cup_paper"/>
      <geom name="cup_wall2" class="collision" type="box" size="0.0008 0.007 0.0403" pos="0.0182 0.0229 0.04" quat="0.8992 -0.027 0.056 0.433" mass="0.0015"/>
      <geom name="cup_wall3_visual" class="visual" type="box" size="0.0008 0.007 0.0403" pos="0.0065 0.0285 0.04" quat="0.7803 -0.0387 0.0486 0.6223" material="cup_paper"/>
      <geom name="cup_wall3" class="collision" type="box" size="0.0008 0.007 0.0403" pos="0.0065 0.0285 0.04" quat="0.7803 -0.0387 0.0486 0.6223" mass="0.0015"/>
      <geom name="cup_wall4_visual" class="visual" type="box" size="0.0008 0.007 0.0403" pos="-0.0065 0.0285 0.04" quat="0.6223 -0.0486 0.0387 0.7803" material="cup_paper"/>
      <geom name="cup_wall4" class="collision" type="box" size="0.0008 0.007 0.0403" pos="-0.0065 0.0285 0.04" quat="0.6223 -0.0486 0.0387 0.7803" mass="0.0015"/>
      <geom name="cup_wall5_visual" class="visual" type="box" size="0.0008 0.007 0.0403" pos="-0.0182 0.0229 0.04" quat="0.433 -0.056 0.027 0.8992" material="cup_paper"/>
      <geom name="cup_wall5" class="collision" type="box" size="0.0008 0.007 0.0403" pos="-0.0182 0.0229 0.04" quat="0.433 -0.056 0.027 0.8992" mass="0.0015"/>
      <geom name="cup_wall6_visual" class="visual" type="box" size="0.0008 0.007 0.0403" pos="-0.0263 0.0127 0.04" quat="0.2221 -0.0606 0.0138 0.973" material="cup_paper"/>
      <geom name="cup_wall6" class="collision" type="box" size="0.0008 0.007 0.0403" pos="-0.0263 0.0127 0.04" quat="0.2221 -0.0606 0.0138 0.973" mass="0.0015"/>
      <geom name="cup_wall7_visual" class="visual" type="box" size="0.0008 0.007 0.0403" pos="-0.0292 0 0.04" quat="0 -0.0621 0 0.9981" material="cup_paper"/>
      <geom name="cup_wall7" class="collision" type="box" size="0.0008 0.007 0.0403" pos="-0.0292 0 0.04" quat="0 -0.0621 0 0.9981" mass="0.0015"/>
      <geom name="cup_wall8_visual" class="visual" type="box" size="0.0008 0.007 0.0403" pos="-0.0263 -0.0127 0.04" quat="-0.2221 -0.0606 -0.0138 0.973" material="cup_paper"/>
      <geom name="cup_wall8" class="collision" type="box" size="0.0008 0.007 0.0403" pos="-0.0263 -0.0127 0.04" quat="-0.2221 -0.0606 -0.0138 0.973" mass="0.0015"/>
      <geom name="cup_wall9_visual" class="visual" type="box" size="0.0008 0.007 0.0403" pos="-0.0182 -0.0229 0.04" quat="-0.433 -0.056 -0.027 0.8992" material="cup_paper"/>
      <geom name="cup_wall9" class="collision" type="box" size="0.0008 0.007 0.0403" pos="-0.0182 -0.0229 0.04" quat="-0.433 -0.056 -0.027 0.8992" mass="0.0015"/>
      <geom name="cup_wall10_visual" class="visual" type="box" size="0.0008 0.007 0.0403" pos="-0.0065 -0.0285 0.04" quat="-0.6223 -0.0486 -0.0387 0.7803" material="cup_paper"/>
      <geom name="cup_wall10" class="collision" type="box" size="0.0008 0.007 0.0403" pos="-0.0065 -0.0285 0.04" quat="-0.6223 -0.0486 -0.0387 0.7803" mass="0.0015"/>
      <geom name="cup_wall11_visual" class="visual" type="box" size="0.0008 0.007 0.0403" pos="0.0065 -0.0285 0.04" quat="-0.7803 -0.0387 -0.0486 0.6223" material="cup_paper"/>
      <geom name="cup_wall11" class="collision" type="box" size="0.0008 0.007 0.0403" pos="0.0065 -0.0285 0.04" quat="-0.7803 -0.0387 -0.0486 0.6223" mass="0.0015"/>
      <geom name="cup_wall12_visual" class="visual" type="box" size="0.0008 0.007 0.0403" pos="0.0182 -0.0229 0.04" quat="-0.8992 -0.027 -0.056 0.433" material="cup_paper"/>
      <geom name="cup_wall12" class="collision" type="box" size="0.0008 0.007 0.0403" pos="0.0182 -0.0229 0.04" quat="-0.8992 -0.027 -0.056 0.433" mass="0.0015"/>
      <geom name="cup_wall13_visual" class="visual" type="box" size="0.0008 0.007 0.0403" pos="0.0263 -0.0127 0.04" quat="-0.973 -0.0138 -0.0606 0.2221" material="cup_paper"/>
      <geom name="cup_wall13" class="collision" type="box" size="0.0008 0.007 0.0403" pos="0.0263 -0.0127 0.04" quat="-0.973 -0.0138 -0.0606 0.2221" mass="0.0015"/>
      <geom name="cup_band" class="visual" type="cylinder" size="0.0345 0.004" pos="0 0 0.074" material="cup_band"/>
      <site name="cup_interior" type="cylinder" pos="0 0 0.042" size="0.022 0.036" rgba="0.2 0.9 0.2 0.3" group="4"/>
      <site name="cup_rim" type="sphere" pos="0 0 0.08" size="0.004" rgba="0.2 0.9 0.2 0.3" group="4"/>
    </body>
  </worldbody>
</mujoco>
