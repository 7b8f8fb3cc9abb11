<mujoco model="plate">
  <!-- Shallow ceramic dish, 0.25 m across: base disk and a rim of 16 angled boxes rising to 2.4 cm. -->
  <compiler angle="radian"/>

  <default>
    <default class="plate">
      <default class="visual">
        <geom contype="0" conaffinity="0" group="2" density="0"/>
      </default>
      <default class="collision">
        <geom group="3"/>
      </default>
    </default>
  </default>

  <asset>
    <material name="plate_ceramic" rgba="0.96 0.94 0.86 1"/>
    <material name="plate_inner" rgba="0.55 0.7 0.85 1"/>
  </asset>

  <worldbody>
    <body name="plate" childclass="plate">
      <geom name="plate_base_visual" class="visual" type="cylinder" size="0.085 0.004" pos="0 0 0.004" material="plate_ceramic"/>
      <geom name="plate_base" class="collision" type="cylinder" size="0.085 0.004" pos="0 0 0.004" mass="0.2"/>
      <geom name="plate_rim0_visual" class="visual" type="box" size="0.0242 0.0231 0.0025" pos="0.1034 0 0.0127" quat="0.982 0 -0.1891 0" material="plate_ceramic"/>
      <geom name="plate_rim0" class="collision" type="box" size="0.0242 0.0231 0.0025" pos="0.1034 0 0.0127" quat="0.982 0 -0.1891 0" mass="0.01"/>
      <geom name="plate_rim1_visual" class="visual" type="box" size="0.0242 0.0231 0.0025" pos="0.0956 0.0396 0.0127" quat="0.9631 0.0369 -0.1855 0.1916" material="plate_ceramic"/>
      <geom name="plate_rim1" class="collision" type="box" size="0.0242 0.0231 0.0025" pos="0.0956 0.0396 0.0127" quat="0.9631 0.0369 -0.1855 0.1916" mass="0.01"/>
      <geom name="plate_rim2_visual" class="visual" type="box" size="0.0242 0.0231 0.0025" pos="0.0731 0.0731 0.0127" quat="0.9072 0.0724 -0.1747 0.3758" material="plate_ceramic"/>
      <geom name="plate_rim2" class="collision" type="box" size="0.0242 0.0231 0.0025" pos="0.0731 0.0731 0.0127" quat="0.9072 0.0724 -0.1747 0.3758" mass="0.01"/>
      <geom name="plate_rim3_visual" class="visual" type="box" size="0.0242 0.0231 0.0025" pos="0.0396 0.0956 0.0127" quat="0.8165 0.1051 -0.1572 0.5455" material="plate_ceramic"/>
      <geom name="plate_rim3" class="collision" type="box" size="0.0242 0.0231 0.0025" pos="0.0396 0.0956 0.0127" quat="0.8165 0.1051 -0.1572 0.5455" mass="0.01"/>
      <geom name="plate_rim4_visual" class="visual" type="box" size="0.0242 0.0231 0.0025" pos="0 0.1034 0.0127" quat="0.6943 0.1337 -0.1337 0.6943" material="plate_ceramic"/>
      <geom name="plate_rim4" class="collision" type="box" size="0.0242 0.0231 0.0025" pos="0 0.1034 0.0127" quat="0.6943 0.1337 -0.1337 0.6943" mass="0.01"/>
      <geom name="plate_rim5_visual" class="visual" type="box" size="0.0242 0.0231 0.0025" pos="-0.0396 0.0956 0.0127" quat="0.5455 0.1572 -0.1051 0.8165" material="plate_ceramic"/>
      <geom name="plate_rim5" class="collision" type="box" size="0.0242 0.0231 0.0025" pos="-0.0396 0.0956 0.0127" quat="0.5455 0.1572 -0.1051 0.8165" mass="0.01"/>
      <geom name="plate_rim6_visual" class="visual" type="box" size="0.0242 0.0231 0.0025" pos="-0.0731 0.0731 0.0127" quat="0.3758 0.1747 -0.0724 0.9072" material="plate_ceramic"/>
      <geom name="plate_rim6" class="collision" type="box" size="0.0242 0.0231 0.0025" pos="-0.0731 0.0731 0.0127" quat="0.3758 0.1747 -0.0724 0.9072" mass="0.01"/>
      <geom name="plate_rim7_visual" class="visual" type="box" size="0.0242 0.0231 0.0025" pos="-0.0956 0.0396 0.0127" quat="0.1916 0.1855 -0.0369 0.9631" material="plate_ceramic"/>
      <geom name="plate_rim7" class="collision" type="box" size="0.0242 0.0231 0.0025" pos="-0.0956 0.0396 0.0127" quat="0.1916 0.1855 -0.0369 0.9631" mass="0.01"/>
      <geom name="plate_rim8_visual" class="visual" type="box" size="0.0242 0.0231 0.0025" pos="-0.1034 0 0.0127" quat="0 0.1891 0 0.982" material="plate_ceramic"/>
      <geom name="plate_rim8" class="collision" type="box" size="0.0242 0.0231 0.0025" pos="-0.1034 0 0.0127" quat="0 0.1891 0 0.982" mass="0.01"/>
      <geom name="plate_rim9_visual" class="visual" type="box" size="0.0242 0.0231 0.0025" pos="-0.0956 -0.0396 0.0127" quat="-0.1916 0.1855 0.0369 0.9631" material="plate_ceramic"/>
      <geom name="plate_rim9" class="collision" type="box" size="0.0242 0.0231 0.0025" pos="-0.0956 -0.0396 0.0127" quat="-0.1916 0.1855 0.0369 0.9631" mass="0.01"/>
      <geom name="plate_rim10_visual" class="visual" type="box" size="0.0242 0.0231 0.0025" pos="-0.0731 -0.0731 0.0127" quat="-0.3758 0.1747 0.0724 0.9072" material="plate_ceramic"/>
      <geom name="plate_rim10" class="collision" type="box" size="0.0242 0.0231 0.0025" pos="-0.0731 -0.0731 0.0127" quat="-0.3758 0.1747 0.0724 0.9072" mass="0.01"/>
      <geom name="plate_rim11_visual" class="visual" type="box" size="0.0242 0.0231 0.0025" pos="-0.0396 -0.0956 0.0127" quat="-0.5455 0.1572 0.1051 0.8165" material="plate_ceramic"/>
      <geom name="plate_rim11" class="collision" type="box" size="0.0242 0.0231 0.0025" pos="-0.0396 -0.0956 0.0127" quat="-0.5455 0.1572 0.1051 0.8165" mass="0.01"/>
      <geom name="plate_rim12_visual" class="visual" type="box" size="0.0242 0.0231 0.0025" pos="0 -0.1034 0.0127" quat="-0.6943 0.1337 0.1337 0.6943" material="plate_ceramic"/>
      <geom name="plate_rim12" class="collision" type="box" size="0.0242 0.0231 0.0025" pos="0 -0.1034 0.0127" quat="-0.6943 0.1337 0.1337 0.6943" mass="0.01"/>
      <geom name="plate_rim13_visual" class="visual" type="box" size="0.0242 0.0231 0.0025" pos="0.0396 -0.0956 0.0127" quat="-0.8165 0.1051 0.1572 0.5455" material="plate_ceramic"/>
      <geom name="plate_rim13" class="collision" type="box" size="0.0242 0.0231 0.0025" pos="0.0396 -0.0956 0.0127" quat="-0.8165 0.1051 0.1572 0.5455" mass="0.01"/>
      <geom name="plate_rim14_visual" class="visual" type="box" size="0.0242 0.0231 0.0025" pos="0.0731 -0.0731 0.0127" quat="-0.9072 0.0724 0.1747 0.3758" material="plate_ceramic"/>
      <geom name="plate_rim14" class="collision" type="box" size="0.0242 0.0231 0.0025" pos="0.0731 -0.0731 0.0127" quat="-0.9072 0.0724 0.1747 0.3758" mass="0.01"/>
      <geom name="plate_rim15_visual" class="visual" type="box" size="0.0242 0.0231 0.0025" pos="0.0956 -0.0396 0.0127" quat="-0.9631 0.0369 0.1855 0.1916" material="plate_ceramic"/>
      <geom name="plate_rim15" class="collision" type="box" size="0.0242 0.0231 0.0025" pos="0.0956 -0.0396 0.0127" quat="-0.9631 0.0369 0.1855 0.1916" mass="0.01"/>
      <geom name="plate_inner" class="visual" type="cylinder" size="0.07 0.0003" pos="0 0 0.0081" material="plate_inner"/>
      <site name="plate_surface" type="cylinder" pos="0 0 0.009" size="0.085 0.001" rgba="0.2 0.9 0.2 0.3" group="4"/>
    </body>
  </worldbody>
</mujoco>
