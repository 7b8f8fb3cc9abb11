<mujoco model="towel">
  <!-- Hand towel, 0.3 x 0.2 m deformable cloth (flexcomp grid 13 x 3 vertices, inextensible edges), 0.06 kg. Lies flat in the x-y plane at z = 0.004. -->
  <compiler angle="radian"/>

  <default>
    <default class="towel">
      <default class="visual">
        <geom contype="0" conaffinity="0" group="2" density="0"/>
      </default>
      <default class="collision">
        <geom group="3"/>
      </default>
    </default>
  </default>

  <asset>
    <material name="towel_cloth" rgba="0.85 0.3 0.45 1"/>
  </asset>

  <worldbody>
    <body name="towel" childclass="towel">
      <flexcomp name="towel_cloth" type="grid" dim="2" count="13 3 1" spacing="0.025 0.1 0.01" pos="0 0 0.004" radius="0.004" mass="0.06" material="towel_cloth">
        <edge equality="true" damping="0.002"/>
        <contact selfcollide="none" condim="3" friction="0.5 0.005 0.0001" solref="0.01 1"/>
      </flexcomp>
    </body>
  </worldbody>
</mujoco>
