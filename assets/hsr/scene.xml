<mujoco model="hsr scene">
  <include file="hsr.xml"/>

  <statistic center="0.3 0 0.6" extent="1.6"/>
  <!-- extent 1.6 m: near/far planes at 0.01 / 50 x extent, i.e. 1.6 cm and 80 m. -->

  <visual>
    <headlight diffuse="0.6 0.6 0.6" ambient="0.3 0.3 0.3" specular="0 0 0"/>
    <rgba haze="0.15 0.25 0.35 1"/>
    <global azimuth="150" elevation="-25" offwidth="640" offheight="480"/>
    <quality shadowsize="0"/>
  </visual>

  <asset>
    <texture type="2d" name="floor_grid" builtin="checker" mark="edge" rgb1="0.72 0.66 0.58"
             rgb2="0.66 0.6 0.52" markrgb="0.6 0.55 0.48" width="300" height="300"/>
    <material name="floor_mat" texture="floor_grid" texuniform="true" texrepeat="4 4"
              reflectance="0"/>
    <material name="wall_mat" rgba="0.86 0.84 0.8 1"/>
    <material name="ceiling_mat" rgba="0.95 0.95 0.95 1"/>
  </asset>

  <worldbody>
    <light name="ceiling" pos="0 0 3" dir="0 0 -1" directional="true" castshadow="false"
           diffuse="0.5 0.5 0.5"/>
    <!-- The floor collides with props (contype 1) but not with the robot, whose base rides on
         planar joints above it. -->
    <geom name="floor" type="plane" size="0 0 0.05" material="floor_mat" contype="2"
          conaffinity="1" group="3"/>
    <!-- What the cameras see of the floor: a thin box. llvmpipe draws MuJoCo's plane geoms
         slowly (~6 ms of a 7 ms 128 px frame); the plane above, in hidden group 3, keeps the
         contacts. -->
    <geom name="floor_visual" type="box" size="3.5 3.5 0.005" pos="0 0 -0.005"
          material="floor_mat" contype="0" conaffinity="0" group="0"/>
    <!-- A 7 x 7 m room: every camera ray ends on a surface, so depth is finite everywhere and
         one render gives both colour and depth. The walls stop props and the robot. -->
    <geom name="wall_front" type="box" size="0.05 3.5 1.25" pos="3.55 0 1.25" material="wall_mat"/>
    <geom name="wall_back" type="box" size="0.05 3.5 1.25" pos="-3.55 0 1.25" material="wall_mat"/>
    <geom name="wall_left" type="box" size="3.5 0.05 1.25" pos="0 3.55 1.25" material="wall_mat"/>
    <geom name="wall_right" type="box" size="3.5 0.05 1.25" pos="0 -3.55 1.25" material="wall_mat"/>
    <geom name="ceiling" type="box" size="3.6 3.6 0.05" pos="0 0 2.55" material="ceiling_mat"
          contype="0" conaffinity="0"/>
  </worldbody>
</mujoco>
