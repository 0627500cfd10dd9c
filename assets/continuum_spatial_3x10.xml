<mujoco model="continuum_spatial_3x10">
  <compiler angle="radian" inertiafromgeom="false"/>

  <option timestep="0.01" gravity="0 0 0" integrator="discrete">
    <flag contact="disable"/>
  </option>

  <statistic extent="0.6" center="0 0.09 0"/>

  <visual>
    <global offwidth="1280" offheight="960"/>
  </visual>

  <asset>
    <texture type="skybox" colorspace="auto" name="sky" builtin="flat" rgb1="0.9 0.92 0.95" rgb2="0.9 0.92 0.95" width="8" height="48"/>
  </asset>

  <worldbody>
    <geom name="floor" size="0.6 0.6 0.01" pos="0 -0.15 0" quat="0.707107 -0.707107 0 0" type="plane" contype="0" conaffinity="0" rgba="0.97 0.97 0.97 1"/>
    <geom name="base" size="0.015 0.005 0.015" pos="0 -0.005 0" type="box" contype="0" conaffinity="0" rgba="0.2 0.2 0.2 1"/>
    <camera name="overview" quat="0.942244 -0.14374 0.299056 0.0456212" pos="0.27 0.27 0.6"/>
    <light name="key" castshadow="false" pos="0.3 0.9 0.6" dir="-0.249136 -0.830455 -0.498273" type="directional"/>
    <body name="s0_link0">
      <inertial pos="0 0.005 0" mass="0.000981748" diaginertia="1.43172e-08 1.22718e-08 1.43172e-08"/>
      <joint name="s0_start" stiffness="8" armature="1e-06" damping="0.8"/>
      <joint name="s0_start_x" stiffness="4" armature="1e-06" damping="0.4" axis="1 0 0"/>
      <joint name="s0_start_z2" stiffness="8" armature="1e-06" damping="0.8"/>
      <geom name="s0_geom0" size="0.005 0.005" pos="0 0.005 0" quat="0.707107 0.707107 0 0" type="capsule" contype="0" conaffinity="0" group="1" rgba="0.9 0.35 0.2 1"/>
      <body name="s0_link1" pos="0 0.01 0">
        <inertial pos="0 0.005 0" mass="0.000981748" diaginertia="1.43172e-08 1.22718e-08 1.43172e-08"/>
        <joint name="s0_hinge1" stiffness="4" armature="1e-06" damping="0.4"/>
        <joint name="s0_hinge1_x" stiffness="2" armature="1e-06" damping="0.2" axis="1 0 0"/>
        <joint name="s0_hinge1_z2" stiffness="4" armature="1e-06" damping="0.4"/>
        <geom name="s0_geom1" size="0.005 0.005" pos="0 0.005 0" quat="0.707107 0.707107 0 0" type="capsule" contype="0" conaffinity="0" group="1" rgba="0.9 0.35 0.2 1"/>
        <body name="s0_link2" pos="0 0.01 0">
          <inertial pos="0 0.005 0" mass="0.000981748" diaginertia="1.43172e-08 1.22718e-08 1.43172e-08"/>
          <joint name="s0_hinge2" stiffness="4" armature="1e-06" damping="0.4"/>
          <joint name="s0_hinge2_x" stiffness="2" armature="1e-06" damping="0.2" axis="1 0 0"/>
          <joint name="s0_hinge2_z2" stiffness="4" armature="1e-06" damping="0.4"/>
          <geom name="s0_geom2" size="0.005 0.005" pos="0 0.005 0" quat="0.707107 0.707107 0 0" type="capsule" contype="0" conaffinity="0" group="1" rgba="0.9 0.35 0.2 1"/>
          <body name="s0_link3" pos="0 0.01 0">
            <inertial pos="0 0.005 0" mass="0.000981748" diaginertia="1.43172e-08 1.22718e-08 1.43172e-08"/>
            <joint name="s0_hinge3" stiffness="4" armature="1e-06" damping="0.4"/>
            <joint name="s0_hinge3_x" stiffness="2" armature="1e-06" damping="0.2" axis="1 0 0"/>
            <joint name="s0_hinge3_z2" stiffness="4" armature="1e-06" damping="0.4"/>
            <geom name="s0_geom3" size="0.005 0.005" pos="0 0.005 0" quat="0.707107 0.707107 0 0" type="capsule" contype="0" conaffinity="0" group="1" rgba="0.9 0.35 0.2 1"/>
            <body name="s0_link4" pos="0 0.01 0">
              <inertial pos="0 0.005 0" mass="0.000981748" diaginertia="1.43172e-08 1.22718e-08 1.43172e-08"/>
              <joint name="s0_hinge4" stiffness="4" armature="1e-06" damping="0.4"/>
              <joint name="s0_hinge4_x" stiffness="2" armature="1e-06" damping="0.2" axis="1 0 0"/>
              <joint name="s0_hinge4_z2" stiffness="4" armature="1e-06" damping="0.4"/>
              <geom name="s0_geom4" size="0.005 0.005" pos="0 0.005 0" quat="0.707107 0.707107 0 0" type="capsule" contype="0" conaffinity="0" group="1" rgba="0.9 0.35 0.2 1"/>
              <body name="s0_link5" pos="0 0.01 0">
                <inertial pos="0 0.005 0" mass="0.000981748" diaginertia="1.43172e-08 1.22718e-08 1.43172e-08"/>
                <joint name="s0_hinge5" stiffness="4" armature="1e-06" damping="0.4"/>
                <joint name="s0_hinge5_x" stiffness="2" armature="1e-06" damping="0.2" axis="1 0 0"/>
                <joint name="s0_hinge5_z2" stiffness="4" armature="1e-06" damping="0.4"/>
                <geom name="s0_geom5" size="0.005 0.005" pos="0 0.005 0" quat="0.707107 0.707107 0 0" type="capsule" contype="0" conaffinity="0" group="1" rgba="0.9 0.35 0.2 1"/>
                <body name="s0_link6" pos="0 0.01 0">
                  <inertial pos="0 0.005 0" mass="0.000981748" diaginertia="1.43172e-08 1.22718e-08 1.43172e-08"/>
                  <joint name="s0_hinge6" stiffness="4" armature="1e-06" damping="0.4"/>
                  <joint name="s0_hinge6_x" stiffness="2" armature="1e-06" damping="0.2" axis="1 0 0"/>
                  <joint name="s0_hinge6_z2" stiffness="4" armature="1e-06" damping="0.4"/>
                  <geom name="s0_geom6" size="0.005 0.005" pos="0 0.005 0" quat="0.707107 0.707107 0 0" type="capsule" contype="0" conaffinity="0" group="1" rgba="0.9 0.35 0.2 1"/>
                  <body name="s0_link7" pos="0 0.01 0">
                    <inertial pos="0 0.005 0" mass="0.000981748" diaginertia="1.43172e-08 1.22718e-08 1.43172e-08"/>
                    <joint name="s0_hinge7" stiffness="4" armature="1e-06" damping="0.4"/>
                    <joint name="s0_hinge7_x" stiffness="2" armature="1e-06" damping="0.2" axis="1 0 0"/>
                    <joint name="s0_hinge7_z2" stiffness="4" armature="1e-06" damping="0.4"/>
                    <geom name="s0_geom7" size="0.005 0.005" pos="0 0.005 0" quat="0.707107 0.707107 0 0" type="capsule" contype="0" conaffinity="0" group="1" rgba="0.9 0.35 0.2 1"/>
                    <body name="s0_link8" pos="0 0.01 0">
                      <inertial pos="0 0.005 0" mass="0.000981748" diaginertia="1.43172e-08 1.22718e-08 1.43172e-08"/>
                      <joint name="s0_hinge8" stiffness="4" armature="1e-06" damping="0.4"/>
                      <joint name="s0_hinge8_x" stiffness="2" armature="1e-06" damping="0.2" axis="1 0 0"/>
                      <joint name="s0_hinge8_z2" stiffness="4" armature="1e-06" damping="0.4"/>
                      <geom name="s0_geom8" size="0.005 0.005" pos="0 0.005 0" quat="0.707107 0.707107 0 0" type="capsule" contype="0" conaffinity="0" group="1" rgba="0.9 0.35 0.2 1"/>
                      <body name="s0_link9" pos="0 0.01 0">
                        <inertial pos="0 0.005 0" mass="0.000981748" diaginertia="1.43172e-08 1.22718e-08 1.43172e-08"/>
                        <joint name="s0_hinge9" stiffness="4" armature="1e-06" damping="0.4"/>
                        <joint name="s0_hinge9_x" stiffness="2" armature="1e-06" damping="0.2" axis="1 0 0"/>
                        <joint name="s0_hinge9_z2" stiffness="4" armature="1e-06" damping="0.4"/>
                        <geom name="s0_geom9" size="0.005 0.005" pos="0 0.005 0" quat="0.707107 0.707107 0 0" type="capsule" contype="0" conaffinity="0" group="1" rgba="0.9 0.35 0.2 1"/>
                        <body name="s1_link0" pos="0 0.01 0">
                          <inertial pos="0 0.005 0" mass="0.000981748" diaginertia="1.43172e-08 1.22718e-08 1.43172e-08"/>
                          <joint name="s0_end" stiffness="8" armature="1e-06" damping="0.8"/>
                          <joint name="s0_end_x" stiffness="4" armature="1e-06" damping="0.4" axis="1 0 0"/>
                          <joint name="s0_end_z2" stiffness="8" armature="1e-06" damping="0.8"/>
                          <joint name="s1_start" stiffness="8" armature="1e-06" damping="0.8"/>
                          <joint name="s1_start_x" stiffness="4" armature="1e-06" damping="0.4" axis="1 0 0"/>
                          <joint name="s1_start_z2" stiffness="8" armature="1e-06" damping="0.8"/>
                          <geom name="s1_geom0" size="0.005 0.005" pos="0 0.005 0" quat="0.707107 0.707107 0 0" type="capsule" contype="0" conaffinity="0" group="1" rgba="0.2 0.55 0.9 1"/>
                          <body name="s1_link1" pos="0 0.01 0">
                            <inertial pos="0 0.005 0" mass="0.000981748" diaginertia="1.43172e-08 1.22718e-08 1.43172e-08"/>
                            <joint name="s1_hinge1" stiffness="4" armature="1e-06" damping="0.4"/>
                            <joint name="s1_hinge1_x" stiffness="2" armature="1e-06" damping="0.2" axis="1 0 0"/>
                            <joint name="s1_hinge1_z2" stiffness="4" armature="1e-06" damping="0.4"/>
                            <geom name="s1_geom1" size="0.005 0.005" pos="0 0.005 0" quat="0.707107 0.707107 0 0" type="capsule" contype="0" conaffinity="0" group="1" rgba="0.2 0.55 0.9 1"/>
                            <body name="s1_link2" pos="0 0.01 0">
                              <inertial pos="0 0.005 0" mass="0.000981748" diaginertia="1.43172e-08 1.22718e-08 1.43172e-08"/>
                              <joint name="s1_hinge2" stiffness="4" armature="1e-06" damping="0.4"/>
                              <joint name="s1_hinge2_x" stiffness="2" armature="1e-06" damping="0.2" axis="1 0 0"/>
                              <joint name="s1_hinge2_z2" stiffness="4" armature="1e-06" damping="0.4"/>
                              <geom name="s1_geom2" size="0.005 0.005" pos="0 0.005 0" quat="0.707107 0.707107 0 0" type="capsule" contype="0" conaffinity="0" group="1" rgba="0.2 0.55 0.9 1"/>
                              <body name="s1_link3" pos="0 0.01 0">
                                <inertial pos="0 0.005 0" mass="0.000981748" diaginertia="1.43172e-08 1.22718e-08 1.43172e-08"/>
                                <joint name="s1_hinge3" stiffness="4" armature="1e-06" damping="0.4"/>
                                <joint name="s1_hinge3_x" stiffness="2" armature="1e-06" damping="0.2" axis="1 0 0"/>
                                <joint name="s1_hinge3_z2" stiffness="4" armature="1e-06" damping="0.4"/>
                                <geom name="s1_geom3" size="0.005 0.005" pos="0 0.005 0" quat="0.707107 0.707107 0 0" type="capsule" contype="0" conaffinity="0" group="1" rgba="0.2 0.55 0.9 1"/>
                                <body name="s1_link4" pos="0 0.01 0">
                                  <inertial pos="0 0.005 0" mass="0.000981748" diaginertia="1.43172e-08 1.22718e-08 1.43172e-08"/>
                                  <joint name="s1_hinge4" stiffness="4" armature="1e-06" damping="0.4"/>
                                  <joint name="s1_hinge4_x" stiffness="2" armature="1e-06" damping="0.2" axis="1 0 0"/>
                                  <joint name="s1_hinge4_z2" stiffness="4" armature="1e-06" damping="0.4"/>
                                  <geom name="s1_geom4" size="0.005 0.005" pos="0 0.005 0" quat="0.707107 0.707107 0 0" type="capsule" contype="0" conaffinity="0" group="1" rgba="0.2 0.55 0.9 1"/>
                                  <body name="s1_link5" pos="0 0.01 0">
                                    <inertial pos="0 0.005 0" mass="0.000981748" diaginertia="1.43172e-08 1.22718e-08 1.43172e-08"/>
                                    <joint name="s1_hinge5" stiffness="4" armature="1e-06" damping="0.4"/>
                                    <joint name="s1_hinge5_x" stiffness="2" armature="1e-06" damping="0.2" axis="1 0 0"/>
                                    <joint name="s1_hinge5_z2" stiffness="4" armature="1e-06" damping="0.4"/>
                                    <geom name="s1_geom5" size="0.005 0.005" pos="0 0.005 0" quat="0.707107 0.707107 0 0" type="capsule" contype="0" conaffinity="0" group="1" rgba="0.2 0.55 0.9 1"/>
                                    <body name="s1_link6" pos="0 0.01 0">
                                      <inertial pos="0 0.005 0" mass="0.000981748" diaginertia="1.43172e-08 1.22718e-08 1.43172e-08"/>
                                      <joint name="s1_hinge6" stiffness="4" armature="1e-06" damping="0.4"/>
                                      <joint name="s1_hinge6_x" stiffness="2" armature="1e-06" damping="0.2" axis="1 0 0"/>
                                      <joint name="s1_hinge6_z2" stiffness="4" armature="1e-06" damping="0.4"/>
                                      <geom name="s1_geom6" size="0.005 0.005" pos="0 0.005 0" quat="0.707107 0.707107 0 0" type="capsule" contype="0" conaffinity="0" group="1" rgba="0.2 0.55 0.9 1"/>
                                      <body name="s1_link7" pos="0 0.01 0">
                                        <inertial pos="0 0.005 0" mass="0.000981748" diaginertia="1.43172e-08 1.22718e-08 1.43172e-08"/>
                                        <joint name="s1_hinge7" stiffness="4" armature="1e-06" damping="0.4"/>
                                        <joint name="s1_hinge7_x" stiffness="2" armature="1e-06" damping="0.2" axis="1 0 0"/>
                                        <joint name="s1_hinge7_z2" stiffness="4" armature="1e-06" damping="0.4"/>
                                        <geom name="s1_geom7" size="0.005 0.005" pos="0 0.005 0" quat="0.707107 0.707107 0 0" type="capsule" contype="0" conaffinity="0" group="1" rgba="0.2 0.55 0.9 1"/>
                                        <body name="s1_link8" pos="0 0.01 0">
                                          <inertial pos="0 0.005 0" mass="0.000981748" diaginertia="1.43172e-08 1.22718e-08 1.43172e-08"/>
                                          <joint name="s1_hinge8" stiffness="4" armature="1e-06" damping="0.4"/>
                                          <joint name="s1_hinge8_x" stiffness="2" armature="1e-06" damping="0.2" axis="1 0 0"/>
                                          <joint name="s1_hinge8_z2" stiffness="4" armature="1e-06" damping="0.4"/>
                                          <geom name="s1_geom8" size="0.005 0.005" pos="0 0.005 0" quat="0.707107 0.707107 0 0" type="capsule" contype="0" conaffinity="0" group="1" rgba="0.2 0.55 0.9 1"/>
                                          <body name="s1_link9" pos="0 0.01 0">
                                            <inertial pos="0 0.005 0" mass="0.000981748" diaginertia="1.43172e-08 1.22718e-08 1.43172e-08"/>
                                            <joint name="s1_hinge9" stiffness="4" armature="1e-06" damping="0.4"/>
                                            <joint name="s1_hinge9_x" stiffness="2" armature="1e-06" damping="0.2" axis="1 0 0"/>
                                            <joint name="s1_hinge9_z2" stiffness="4" armature="1e-06" damping="0.4"/>
                                            <geom name="s1_geom9" size="0.005 0.005" pos="0 0.005 0" quat="0.707107 0.707107 0 0" type="capsule" contype="0" conaffinity="0" group="1" rgba="0.2 0.55 0.9 1"/>
                                            <body name="s2_link0" pos="0 0.01 0">
                                              <inertial pos="0 0.005 0" mass="0.000981748" diaginertia="1.43172e-08 1.22718e-08 1.43172e-08"/>
                                              <joint name="s1_end" stiffness="8" armature="1e-06" damping="0.8"/>
                                              <joint name="s1_end_x" stiffness="4" armature="1e-06" damping="0.4" axis="1 0 0"/>
                                              <joint name="s1_end_z2" stiffness="8" armature="1e-06" damping="0.8"/>
                                              <joint name="s2_start" stiffness="8" armature="1e-06" damping="0.8"/>
                                              <joint name="s2_start_x" stiffness="4" armature="1e-06" damping="0.4" axis="1 0 0"/>
                                              <joint name="s2_start_z2" stiffness="8" armature="1e-06" damping="0.8"/>
                                              <geom name="s2_geom0" size="0.005 0.005" pos="0 0.005 0" quat="0.707107 0.707107 0 0" type="capsule" contype="0" conaffinity="0" group="1" rgba="0.3 0.75 0.35 1"/>
                                              <body name="s2_link1" pos="0 0.01 0">
                                                <inertial pos="0 0.005 0" mass="0.000981748" diaginertia="1.43172e-08 1.22718e-08 1.43172e-08"/>
                                                <joint name="s2_hinge1" stiffness="4" armature="1e-06" damping="0.4"/>
                                                <joint name="s2_hinge1_x" stiffness="2" armature="1e-06" damping="0.2" axis="1 0 0"/>
                                                <joint name="s2_hinge1_z2" stiffness="4" armature="1e-06" damping="0.4"/>
                                                <geom name="s2_geom1" size="0.005 0.005" pos="0 0.005 0" quat="0.707107 0.707107 0 0" type="capsule" contype="0" conaffinity="0" group="1" rgba="0.3 0.75 0.35 1"/>
                                                <body name="s2_link2" pos="0 0.01 0">
                                                  <inertial pos="0 0.005 0" mass="0.000981748" diaginertia="1.43172e-08 1.22718e-08 1.43172e-08"/>
                                                  <joint name="s2_hinge2" stiffness="4" armature="1e-06" damping="0.4"/>
                                                  <joint name="s2_hinge2_x" stiffness="2" armature="1e-06" damping="0.2" axis="1 0 0"/>
                                                  <joint name="s2_hinge2_z2" stiffness="4" armature="1e-06" damping="0.4"/>
                                                  <geom name="s2_geom2" size="0.005 0.005" pos="0 0.005 0" quat="0.707107 0.707107 0 0" type="capsule" contype="0" conaffinity="0" group="1" rgba="0.3 0.75 0.35 1"/>
                                                  <body name="s2_link3" pos="0 0.01 0">
                                                    <inertial pos="0 0.005 0" mass="0.000981748" diaginertia="1.43172e-08 1.22718e-08 1.43172e-08"/>
                                                    <joint name="s2_hinge3" stiffness="4" armature="1e-06" damping="0.4"/>
                                                    <joint name="s2_hinge3_x" stiffness="2" armature="1e-06" damping="0.2" axis="1 0 0"/>
                                                    <joint name="s2_hinge3_z2" stiffness="4" armature="1e-06" damping="0.4"/>
                                                    <geom name="s2_geom3" size="0.005 0.005" pos="0 0.005 0" quat="0.707107 0.707107 0 0" type="capsule" contype="0" conaffinity="0" group="1" rgba="0.3 0.75 0.35 1"/>
                                                    <body name="s2_link4" pos="0 0.01 0">
                                                      <inertial pos="0 0.005 0" mass="0.000981748" diaginertia="1.43172e-08 1.22718e-08 1.43172e-08"/>
                                                      <joint name="s2_hinge4" stiffness="4" armature="1e-06" damping="0.4"/>
                                                      <joint name="s2_hinge4_x" stiffness="2" armature="1e-06" damping="0.2" axis="1 0 0"/>
                                                      <joint name="s2_hinge4_z2" stiffness="4" armature="1e-06" damping="0.4"/>
                                                      <geom name="s2_geom4" size="0.005 0.005" pos="0 0.005 0" quat="0.707107 0.707107 0 0" type="capsule" contype="0" conaffinity="0" group="1" rgba="0.3 0.75 0.35 1"/>
                                                      <body name="s2_link5" pos="0 0.01 0">
                                                        <inertial pos="0 0.005 0" mass="0.000981748" diaginertia="1.43172e-08 1.22718e-08 1.43172e-08"/>
                                                        <joint name="s2_hinge5" stiffness="4" armature="1e-06" damping="0.4"/>
                                                        <joint name="s2_hinge5_x" stiffness="2" armature="1e-06" damping="0.2" axis="1 0 0"/>
                                                        <joint name="s2_hinge5_z2" stiffness="4" armature="1e-06" damping="0.4"/>
                                                        <geom name="s2_geom5" size="0.005 0.005" pos="0 0.005 0" quat="0.707107 0.707107 0 0" type="capsule" contype="0" conaffinity="0" group="1" rgba="0.3 0.75 0.35 1"/>
                                                        <body name="s2_link6" pos="0 0.01 0">
                                                          <inertial pos="0 0.005 0" mass="0.000981748" diaginertia="1.43172e-08 1.22718e-08 1.43172e-08"/>
                                                          <joint name="s2_hinge6" stiffness="4" armature="1e-06" damping="0.4"/>
                                                          <joint name="s2_hinge6_x" stiffness="2" armature="1e-06" damping="0.2" axis="1 0 0"/>
                                                          <joint name="s2_hinge6_z2" stiffness="4" armature="1e-06" damping="0.4"/>
                                                          <geom name="s2_geom6" size="0.005 0.005" pos="0 0.005 0" quat="0.707107 0.707107 0 0" type="capsule" contype="0" conaffinity="0" group="1" rgba="0.3 0.75 0.35 1"/>
                                                          <body name="s2_link7" pos="0 0.01 0">
                                                            <inertial pos="0 0.005 0" mass="0.000981748" diaginertia="1.43172e-08 1.22718e-08 1.43172e-08"/>
                                                            <joint name="s2_hinge7" stiffness="4" armature="1e-06" damping="0.4"/>
                                                            <joint name="s2_hinge7_x" stiffness="2" armature="1e-06" damping="0.2" axis="1 0 0"/>
                                                            <joint name="s2_hinge7_z2" stiffness="4" armature="1e-06" damping="0.4"/>
                                                            <geom name="s2_geom7" size="0.005 0.005" pos="0 0.005 0" quat="0.707107 0.707107 0 0" type="capsule" contype="0" conaffinity="0" group="1" rgba="0.3 0.75 0.35 1"/>
                                                            <body name="s2_link8" pos="0 0.01 0">
                                                              <inertial pos="0 0.005 0" mass="0.000981748" diaginertia="1.43172e-08 1.22718e-08 1.43172e-08"/>
                                                              <joint name="s2_hinge8" stiffness="4" armature="1e-06" damping="0.4"/>
                                                              <joint name="s2_hinge8_x" stiffness="2" armature="1e-06" damping="0.2" axis="1 0 0"/>
                                                              <joint name="s2_hinge8_z2" stiffness="4" armature="1e-06" damping="0.4"/>
                                                              <geom name="s2_geom8" size="0.005 0.005" pos="0 0.005 0" quat="0.707107 0.707107 0 0" type="capsule" contype="0" conaffinity="0" group="1" rgba="0.3 0.75 0.35 1"/>
                                                              <body name="s2_link9" pos="0 0.01 0">
                                                                <inertial pos="0 0.005 0" mass="0.000981748" diaginertia="1.43172e-08 1.22718e-08 1.43172e-08"/>
                                                                <joint name="s2_hinge9" stiffness="4" armature="1e-06" damping="0.4"/>
                                                                <joint name="s2_hinge9_x" stiffness="2" armature="1e-06" damping="0.2" axis="1 0 0"/>
                                                                <joint name="s2_hinge9_z2" stiffness="4" armature="1e-06" damping="0.4"/>
                                                                <geom name="s2_geom9" size="0.005 0.005" pos="0 0.005 0" quat="0.707107 0.707107 0 0" type="capsule" contype="0" conaffinity="0" group="1" rgba="0.3 0.75 0.35 1"/>
                                                                <body name="tip" pos="0 0.01 0">
                                                                  <inertial pos="0 0 0" mass="1e-09" diaginertia="1e-15 1e-15 1e-15"/>
                                                                  <joint name="s2_end" stiffness="8" armature="1e-06" damping="0.8"/>
                                                                  <joint name="s2_end_x" stiffness="4" armature="1e-06" damping="0.4" axis="1 0 0"/>
                                                                  <joint name="s2_end_z2" stiffness="8" armature="1e-06" damping="0.8"/>
                                                                  <geom name="tip_cap" size="0.005" contype="0" conaffinity="0" group="1" rgba="0.15 0.15 0.15 1"/>
                                                                  <site name="tip" size="0.0025" rgba="0 0 0 0"/>
                                                                  <camera name="tip_follow" pos="0 0 0.36" mode="trackcom"/>
                                                                </body>
                                                              </body>
                                                            </body>
                                                          </body>
                                                        </body>
                                                      </body>
                                                    </body>
                                                  </body>
                                                </body>
                                              </body>
                                            </body>
                                          </body>
                                        </body>
                                      </body>
                                    </body>
                                  </body>
                                </body>
                              </body>
                            </body>
                          </body>
                        </body>
                      </body>
                    </body>
                  </body>
                </body>
              </body>
            </body>
          </body>
        </body>
      </body>
    </body>
  </worldbody>

  <tendon>
    <fixed name="s0_bend" springlength="0">
      <joint joint="s0_start" coef="1"/>
      <joint joint="s0_start_z2" coef="1"/>
      <joint joint="s0_hinge1" coef="1"/>
      <joint joint="s0_hinge1_z2" coef="1"/>
      <joint joint="s0_hinge2" coef="1"/>
      <joint joint="s0_hinge2_z2" coef="1"/>
      <joint joint="s0_hinge3" coef="1"/>
      <joint joint="s0_hinge3_z2" coef="1"/>
      <joint joint="s0_hinge4" coef="1"/>
      <joint joint="s0_hinge4_z2" coef="1"/>
      <joint joint="s0_hinge5" coef="1"/>
      <joint joint="s0_hinge5_z2" coef="1"/>
      <joint joint="s0_hinge6" coef="1"/>
      <joint joint="s0_hinge6_z2" coef="1"/>
      <joint joint="s0_hinge7" coef="1"/>
      <joint joint="s0_hinge7_z2" coef="1"/>
      <joint joint="s0_hinge8" coef="1"/>
      <joint joint="s0_hinge8_z2" coef="1"/>
      <joint joint="s0_hinge9" coef="1"/>
      <joint joint="s0_hinge9_z2" coef="1"/>
      <joint joint="s0_end" coef="1"/>
      <joint joint="s0_end_z2" coef="1"/>
    </fixed>
    <fixed name="s1_bend" springlength="0">
      <joint joint="s1_start" coef="1"/>
      <joint joint="s1_start_z2" coef="1"/>
      <joint joint="s1_hinge1" coef="1"/>
      <joint joint="s1_hinge1_z2" coef="1"/>
      <joint joint="s1_hinge2" coef="1"/>
      <joint joint="s1_hinge2_z2" coef="1"/>
      <joint joint="s1_hinge3" coef="1"/>
      <joint joint="s1_hinge3_z2" coef="1"/>
      <joint joint="s1_hinge4" coef="1"/>
      <joint joint="s1_hinge4_z2" coef="1"/>
      <joint joint="s1_hinge5" coef="1"/>
      <joint joint="s1_hinge5_z2" coef="1"/>
      <joint joint="s1_hinge6" coef="1"/>
      <joint joint="s1_hinge6_z2" coef="1"/>
      <joint joint="s1_hinge7" coef="1"/>
      <joint joint="s1_hinge7_z2" coef="1"/>
      <joint joint="s1_hinge8" coef="1"/>
      <joint joint="s1_hinge8_z2" coef="1"/>
      <joint joint="s1_hinge9" coef="1"/>
      <joint joint="s1_hinge9_z2" coef="1"/>
      <joint joint="s1_end" coef="1"/>
      <joint joint="s1_end_z2" coef="1"/>
    </fixed>
    <fixed name="s2_bend" springlength="0">
      <joint joint="s2_start" coef="1"/>
      <joint joint="s2_start_z2" coef="1"/>
      <joint joint="s2_hinge1" coef="1"/>
      <joint joint="s2_hinge1_z2" coef="1"/>
      <joint joint="s2_hinge2" coef="1"/>
      <joint joint="s2_hinge2_z2" coef="1"/>
      <joint joint="s2_hinge3" coef="1"/>
      <joint joint="s2_hinge3_z2" coef="1"/>
      <joint joint="s2_hinge4" coef="1"/>
      <joint joint="s2_hinge4_z2" coef="1"/>
      <joint joint="s2_hinge5" coef="1"/>
      <joint joint="s2_hinge5_z2" coef="1"/>
      <joint joint="s2_hinge6" coef="1"/>
      <joint joint="s2_hinge6_z2" coef="1"/>
      <joint joint="s2_hinge7" coef="1"/>
      <joint joint="s2_hinge7_z2" coef="1"/>
      <joint joint="s2_hinge8" coef="1"/>
      <joint joint="s2_hinge8_z2" coef="1"/>
      <joint joint="s2_hinge9" coef="1"/>
      <joint joint="s2_hinge9_z2" coef="1"/>
      <joint joint="s2_end" coef="1"/>
      <joint joint="s2_end_z2" coef="1"/>
    </fixed>
    <fixed name="s0_bend_x" springlength="0">
      <joint joint="s0_start_x" coef="1"/>
      <joint joint="s0_hinge1_x" coef="1"/>
      <joint joint="s0_hinge2_x" coef="1"/>
      <joint joint="s0_hinge3_x" coef="1"/>
      <joint joint="s0_hinge4_x" coef="1"/>
      <joint joint="s0_hinge5_x" coef="1"/>
      <joint joint="s0_hinge6_x" coef="1"/>
      <joint joint="s0_hinge7_x" coef="1"/>
      <joint joint="s0_hinge8_x" coef="1"/>
      <joint joint="s0_hinge9_x" coef="1"/>
      <joint joint="s0_end_x" coef="1"/>
    </fixed>
    <fixed name="s1_bend_x" springlength="0">
      <joint joint="s1_start_x" coef="1"/>
      <joint joint="s1_hinge1_x" coef="1"/>
      <joint joint="s1_hinge2_x" coef="1"/>
      <joint joint="s1_hinge3_x" coef="1"/>
      <joint joint="s1_hinge4_x" coef="1"/>
      <joint joint="s1_hinge5_x" coef="1"/>
      <joint joint="s1_hinge6_x" coef="1"/>
      <joint joint="s1_hinge7_x" coef="1"/>
      <joint joint="s1_hinge8_x" coef="1"/>
      <joint joint="s1_hinge9_x" coef="1"/>
      <joint joint="s1_end_x" coef="1"/>
    </fixed>
    <fixed name="s2_bend_x" springlength="0">
      <joint joint="s2_start_x" coef="1"/>
      <joint joint="s2_hinge1_x" coef="1"/>
      <joint joint="s2_hinge2_x" coef="1"/>
      <joint joint="s2_hinge3_x" coef="1"/>
      <joint joint="s2_hinge4_x" coef="1"/>
      <joint joint="s2_hinge5_x" coef="1"/>
      <joint joint="s2_hinge6_x" coef="1"/>
      <joint joint="s2_hinge7_x" coef="1"/>
      <joint joint="s2_hinge8_x" coef="1"/>
      <joint joint="s2_hinge9_x" coef="1"/>
      <joint joint="s2_end_x" coef="1"/>
    </fixed>
  </tendon>

  <actuator>
    <general name="s0_curvature" tendon="s0_bend" ctrlrange="-1 1" ctrllimited="true" actlimited="true" actrange="-4 16" dyntype="integrator" biastype="affine" gainprm="2.02" biasprm="0 -20 -0.5"/>
    <general name="s1_curvature" tendon="s1_bend" ctrlrange="-1 1" ctrllimited="true" actlimited="true" actrange="-4 16" dyntype="integrator" biastype="affine" gainprm="2.02" biasprm="0 -20 -0.5"/>
    <general name="s2_curvature" tendon="s2_bend" ctrlrange="-1 1" ctrllimited="true" actlimited="true" actrange="-4 16" dyntype="integrator" biastype="affine" gainprm="2.02" biasprm="0 -20 -0.5"/>
    <general name="s0_curvature_x" tendon="s0_bend_x" ctrlrange="-1 1" ctrllimited="true" actlimited="true" actrange="-4 16" dyntype="integrator" biastype="affine" gainprm="2.02" biasprm="0 -20 -0.5"/>
    <general name="s1_curvature_x" tendon="s1_bend_x" ctrlrange="-1 1" ctrllimited="true" actlimited="true" actrange="-4 16" dyntype="integrator" biastype="affine" gainprm="2.02" biasprm="0 -20 -0.5"/>
    <general name="s2_curvature_x" tendon="s2_bend_x" ctrlrange="-1 1" ctrllimited="true" actlimited="true" actrange="-4 16" dyntype="integrator" biastype="affine" gainprm="2.02" biasprm="0 -20 -0.5"/>
  </actuator>

  <sensor>
    <framepos objtype="site" objname="tip" name="tip_pos"/>
  </sensor>
</mujoco>
