<mujoco model="g1_29dof">
  <!-- written by unirelo's make_g1_mjcf from the G1 URDF; do not edit, regenerate -->
  <compiler angle="radian" inertiafromgeom="false" autolimits="true"/>
  <option timestep="0.0050000000000000001" gravity="0 0 -9.81" integrator="Euler" cone="pyramidal" jacobian="sparse"/>
  <size nconmax="300" njmax="800" nstack="500000"/>
  <default>
    <geom contype="1" conaffinity="0" condim="3" friction="1 0 0" margin="0.0050000000000000001" gap="0.0050000000000000001"/>
  </default>
  <asset>
    <hfield name="gravel" nrow="201" ncol="201" size="8 8 0.040000000000000001 0.1"/>
  </asset>
  <worldbody>
    <geom name="terrain_plane" type="plane" size="0 0 1" contype="0" conaffinity="1" priority="1"/>
    <geom name="terrain_gravel" type="hfield" hfield="gravel" pos="0 0 -0.025000000000000001" quat="0.70710678118654757 0 0 0.70710678118654746" contype="0" conaffinity="0" priority="1"/>
    <geom name="terrain_apron" type="plane" size="0 0 1" pos="0 0 -0.025000000000000001" contype="0" conaffinity="0" priority="1"/>
    <body name="pelvis" pos="0 0 1">
      <freejoint name="root"/>
      <inertial pos="0 0 -0.076030060299999994" mass="3.8140000000000001" fullinertia="0.010554882099999999 0.0093147820899999994 0.0079185000000000002 0 2.0999999999999998e-06 0"/>
      <geom name="pelvis_c0" type="box" size="0.054780000000000002 0.062770000000000006 0.057119999999999997" pos="0.00165 1.0000000000000001e-05 -0.089880000000000002" quat="1 0 0 0"/>
      <body name="left_hip_pitch_link" pos="0 0.064451999999999995 -0.1027" quat="1 0 0 0">
        <joint name="left_hip_pitch_joint" type="hinge" axis="0 1 0" range="-2.5306999999999999 2.8797999999999999" limited="true" armature="0.010177520000000001" damping="0" frictionloss="0"/>
        <inertial pos="0.0027409999999999999 0.047791 -0.02606" mass="1.3500000000000001" fullinertia="0.0018109999999999999 0.0014193000000000001 0.0012811999999999999 3.68e-05 -3.4400000000000003e-05 0.00017100000000000001"/>
        <body name="left_hip_roll_link" pos="0 0.051999999999999998 -0.030464999999999999" quat="0.99617868497449569 0 -0.087338580263732479 0">
          <joint name="left_hip_roll_joint" type="hinge" axis="1 0 0" range="-0.52359999999999995 2.9670999999999998" limited="true" armature="0.025101925000000001" damping="0" frictionloss="0"/>
          <inertial pos="0.029812000000000002 -0.0010449999999999999 -0.087933999999999998" mass="1.52" fullinertia="0.0023773000000000002 0.0024123 0.0016595 -3.8e-06 -0.00039080000000000001 1.84e-05"/>
          <geom name="left_hip_roll_link_c0" type="capsule" size="0.044999999999999998 0.040289999999999999" pos="0.026919999999999999 0 -0.038809999999999997" quat="1.7948965149208059e-09 0 1 0"/>
          <body name="left_hip_yaw_link" pos="0.025000999999999999 0 -0.12411999999999999" quat="1 0 0 0">
            <joint name="left_hip_yaw_joint" type="hinge" axis="0 0 1" range="-2.7576000000000001 2.7576000000000001" limited="true" armature="0.010177520000000001" damping="0" frictionloss="0"/>
            <inertial pos="-0.057709000000000003 -0.010980999999999999 -0.15078" mass="1.702" fullinertia="0.0057774000000000002 0.0076124000000000001 0.0031489999999999999 -0.00054109999999999998 -0.0023947999999999999 -0.00070719999999999995"/>
            <geom name="left_hip_yaw_link_c0" type="capsule" size="0.050000000000000003 0.064603129999999995" pos="-0.033266024999999998 0.00107445 -0.095369499999999996" quat="-0.0043154881645860359 0.96348002748009554 -0.015555528992620917 -0.26729316999619612"/>
            <body name="left_knee_link" pos="-0.078272999999999995 0.0021489 -0.17734" quat="0.99617868497449569 0 0.087338580263732479 0">
              <joint name="left_knee_joint" type="hinge" axis="0 1 0" range="-0.087266999999999997 2.8797999999999999" limited="true" armature="0.025101925000000001" damping="0" frictionloss="0"/>
              <inertial pos="0.005457 0.0039639999999999996 -0.12073999999999999" mass="1.9319999999999999" fullinertia="0.011329000000000001 0.011277000000000001 0.0015168 4.8199999999999999e-05 -4.49e-05 -0.00071460000000000002"/>
              <geom name="left_knee_link_c0" type="capsule" size="0.040000000000000001 0.11011858250000001" pos="0.0050000000000000001 -4.7222499999999997e-05 -0.13000500000000001" quat="0.00010723719889150058 0.99973095592985395 0.004720876428007394 -0.022709416142097722"/>
              <body name="left_ankle_pitch_link" pos="0 -9.4444999999999994e-05 -0.30001" quat="1 0 0 0">
                <joint name="left_ankle_pitch_joint" type="hinge" axis="0 1 0" range="-0.87266999999999995 0.52359999999999995" limited="true" armature="0.01" damping="0" frictionloss="0"/>
                <inertial pos="-0.0072690000000000003 0 0.011136999999999999" mass="0.073999999999999996" fullinertia="8.3999999999999992e-06 1.8899999999999999e-05 1.26e-05 0 -2.9000000000000002e-06 0"/>
                <body name="left_ankle_roll_link" pos="0 0 -0.017558000000000001" quat="1 0 0 0">
                  <joint name="left_ankle_roll_joint" type="hinge" axis="1 0 0" range="-0.26179999999999998 0.26179999999999998" limited="true" armature="0.01" damping="0" frictionloss="0"/>
                  <inertial pos="0.026505000000000001 0 -0.016424999999999999" mass="0.60799999999999998" fullinertia="0.0002231 0.0016161000000000001 0.0016666999999999999 1.9999999999999999e-07 8.9099999999999997e-05 -9.9999999999999995e-08"/>
                  <geom name="left_ankle_roll_link_c0" type="sphere" size="0.014999999999999999" pos="-0.050000000000000003 0.025000000000000001 -0.02" quat="1 0 0 0"/>
                  <geom name="left_ankle_roll_link_c1" type="sphere" size="0.014999999999999999" pos="-0.050000000000000003 -0.025000000000000001 -0.02" quat="1 0 0 0"/>
                  <geom name="left_ankle_roll_link_c2" type="sphere" size="0.014999999999999999" pos="0.12 0.029999999999999999 -0.02" quat="1 0 0 0"/>
                  <geom name="left_ankle_roll_link_c3" type="sphere" size="0.014999999999999999" pos="0.12 -0.029999999999999999 -0.02" quat="1 0 0 0"/>
                  <geom name="left_ankle_roll_link_c4" type="box" size="0.095000000000000001 0.035000000000000003 0.02" pos="0.035000000000000003 0 -0.0050000000000000001" quat="1 0 0 0"/>
                </body>
              </body>
            </body>
          </body>
        </body>
      </body>
      <body name="right_hip_pitch_link" pos="0 -0.064451999999999995 -0.1027" quat="1 0 0 0">
        <joint name="right_hip_pitch_joint" type="hinge" axis="0 1 0" range="-2.5306999999999999 2.8797999999999999" limited="true" armature="0.010177520000000001" damping="0" frictionloss="0"/>
        <inertial pos="0.0027409999999999999 -0.047791 -0.02606" mass="1.3500000000000001" fullinertia="0.0018109999999999999 0.0014193000000000001 0.0012811999999999999 -3.68e-05 -3.4400000000000003e-05 -0.00017100000000000001"/>
        <body name="right_hip_roll_link" pos="0 -0.051999999999999998 -0.030464999999999999" quat="0.99617868497449569 0 -0.087338580263732479 0">
          <joint name="right_hip_roll_joint" type="hinge" axis="1 0 0" range="-2.9670999999999998 0.52359999999999995" limited="true" armature="0.025101925000000001" damping="0" frictionloss="0"/>
          <inertial pos="0.029812000000000002 0.0010449999999999999 -0.087933999999999998" mass="1.52" fullinertia="0.0023773000000000002 0.0024123 0.0016595 3.8e-06 -0.00039080000000000001 -1.84e-05"/>
          <geom name="right_hip_roll_link_c0" type="capsule" size="0.044999999999999998 0.040289999999999999" pos="0.026919999999999999 0 -0.038809999999999997" quat="1.7948965149208059e-09 0 1 0"/>
          <body name="right_hip_yaw_link" pos="0.025000999999999999 0 -0.12411999999999999" quat="1 0 0 0">
            <joint name="right_hip_yaw_joint" type="hinge" axis="0 0 1" range="-2.7576000000000001 2.7576000000000001" limited="true" armature="0.010177520000000001" damping="0" frictionloss="0"/>
            <inertial pos="-0.057709000000000003 0.010980999999999999 -0.15078" mass="1.702" fullinertia="0.0057774000000000002 0.0076124000000000001 0.0031489999999999999 0.00054109999999999998 -0.0023947999999999999 0.00070719999999999995"/>
            <geom name="right_hip_yaw_link_c0" type="capsule" size="0.050000000000000003 0.064603129999999995" pos="-0.033266024999999998 -0.00107445 -0.095369499999999996" quat="0.0043154881645860359 0.96348002748009554 0.015555528992620917 -0.26729316999619612"/>
            <body name="right_knee_link" pos="-0.078272999999999995 -0.0021489 -0.17734" quat="0.99617868497449569 0 0.087338580263732479 0">
              <joint name="right_knee_joint" type="hinge" axis="0 1 0" range="-0.087266999999999997 2.8797999999999999" limited="true" armature="0.025101925000000001" damping="0" frictionloss="0"/>
              <inertial pos="0.005457 -0.0039639999999999996 -0.12073999999999999" mass="1.9319999999999999" fullinertia="0.011329000000000001 0.011277000000000001 0.0015168 -4.8199999999999999e-05 4.49e-05 0.00071460000000000002"/>
              <geom name="right_knee_link_c0" type="capsule" size="0.040000000000000001 0.11011858250000001" pos="0.0050000000000000001 4.7222499999999997e-05 -0.13000500000000001" quat="-0.00010723719889150058 0.99973095592985395 -0.004720876428007394 -0.022709416142097722"/>
              <body name="right_ankle_pitch_link" pos="0 9.4444999999999994e-05 -0.30001" quat="1 0 0 0">
                <joint name="right_ankle_pitch_joint" type="hinge" axis="0 1 0" range="-0.87266999999999995 0.52359999999999995" limited="true" armature="0.01" damping="0" frictionloss="0"/>
                <inertial pos="-0.0072690000000000003 0 0.011136999999999999" mass="0.073999999999999996" fullinertia="8.3999999999999992e-06 1.8899999999999999e-05 1.26e-05 0 -2.9000000000000002e-06 0"/>
                <body name="right_ankle_roll_link" pos="0 0 -0.017558000000000001" quat="1 0 0 0">
                  <joint name="right_ankle_roll_joint" type="hinge" axis="1 0 0" range="-0.26179999999999998 0.26179999999999998" limited="true" armature="0.01" damping="0" frictionloss="0"/>
                  <inertial pos="0.026505000000000001 0 -0.016424999999999999" mass="0.60799999999999998" fullinertia="0.0002231 0.0016161000000000001 0.0016666999999999999 -1.9999999999999999e-07 8.9099999999999997e-05 9.9999999999999995e-08"/>
                  <geom name="right_ankle_roll_link_c0" type="sphere" size="0.014999999999999999" pos="-0.050000000000000003 0.025000000000000001 -0.02" quat="1 0 0 0"/>
                  <geom name="right_ankle_roll_link_c1" type="sphere" size="0.014999999999999999" pos="-0.050000000000000003 -0.025000000000000001 -0.02" quat="1 0 0 0"/>
                  <geom name="right_ankle_roll_link_c2" type="sphere" size="0.014999999999999999" pos="0.12 0.029999999999999999 -0.02" quat="1 0 0 0"/>
                  <geom name="right_ankle_roll_link_c3" type="sphere" size="0.014999999999999999" pos="0.12 -0.029999999999999999 -0.02" quat="1 0 0 0"/>
                  <geom name="right_ankle_roll_link_c4" type="box" size="0.095000000000000001 0.035000000000000003 0.02" pos="0.035000000000000003 0 -0.0050000000000000001" quat="1 0 0 0"/>
                </body>
              </body>
            </body>
          </body>
        </body>
      </body>
      <body name="waist_yaw_link" pos="0 0 0" quat="1 0 0 0">
        <joint name="waist_yaw_joint" type="hinge" axis="0 0 1" range="-2.6179999999999999 2.6179999999999999" limited="true" armature="0.014999999999999999" damping="0" frictionloss="0"/>
        <inertial pos="0.0034940000000000001 0.000233 0.018034000000000001" mass="0.214" fullinertia="0.00010673 0.00010422 0.00016249999999999999 2.7030000000000002e-06 -7.6310000000000003e-06 -2.0100000000000001e-07"/>
        <body name="waist_roll_link" pos="-0.0039635 0 0.043999999999999997" quat="1 0 0 0">
          <joint name="waist_roll_joint" type="hinge" axis="1 0 0" range="-0.52000000000000002 0.52000000000000002" limited="true" armature="0.014999999999999999" damping="0" frictionloss="0"/>
          <inertial pos="0 2.3e-05 0" mass="0.085999999999999993" fullinertia="7.0790000000000003e-06 6.3389999999999998e-06 8.2449999999999998e-06 0 0 0"/>
          <body name="torso_link" pos="0 0 0" quat="1 0 0 0">
            <joint name="waist_pitch_joint" type="hinge" axis="0 1 0" range="-0.52000000000000002 0.52000000000000002" limited="true" armature="0.014999999999999999" damping="0" frictionloss="0"/>
            <inertial pos="0.00203133446 0.00033972674899999998 0.18459714499999999" mass="7.8170000000000002" fullinertia="0.12164651999999999 0.10977258500000001 0.027521919400000001 3.1110210300000001e-05 -0.0037428195899999999 -1.5429925499999999e-05"/>
            <geom name="torso_link_c0" type="box" size="0.065134999999999998 0.097699999999999995 0.15025450000000001" pos="0.0084950000000000008 0 0.15134549999999999" quat="1 0 0 0"/>
            <geom name="torso_link_c1" type="box" size="0.060170000000000001 0.067794999999999994 0.092899999999999996" pos="0.0077735 2.5000000000000001e-05 0.38369999999999999" quat="1 0 0 0"/>
            <body name="left_shoulder_pitch_link" pos="0.0039563000000000003 0.10022 0.24778" quat="0.99026407437221964 0.1392014837428143 1.3872204401988457e-05 -9.8686838424204382e-05">
              <joint name="left_shoulder_pitch_joint" type="hinge" axis="0 1 0" range="-3.0891999999999999 2.6703999999999999" limited="true" armature="0.01" damping="0" frictionloss="0"/>
              <inertial pos="0 0.035892 -0.011627999999999999" mass="0.71799999999999997" fullinertia="0.00042910000000000002 0.00045300000000000001 0.00042299999999999998 -9.2e-06 6.3999999999999997e-06 2.26e-05"/>
              <body name="left_shoulder_roll_link" pos="0 0.037999999999999999 -0.013831" quat="0.99026825525484097 -0.13917177384273469 0 0">
                <joint name="left_shoulder_roll_joint" type="hinge" axis="1 0 0" range="-1.5882000000000001 2.2515000000000001" limited="true" armature="0.01" damping="0" frictionloss="0"/>
                <inertial pos="-0.00022700000000000002 0.0072699999999999996 -0.063242999999999994" mass="0.64300000000000002" fullinertia="0.0006177 0.0006912 0.00038939999999999998 -9.9999999999999995e-07 8.6999999999999997e-06 -5.3000000000000001e-06"/>
                <geom name="left_shoulder_roll_link_c0" type="capsule" size="0.029999999999999999 0.014999999999999999" pos="-0.0040000000000000001 0.0060000000000000001 -0.052999999999999999" quat="1 0 0 0"/>
                <body name="left_shoulder_yaw_link" pos="0 0.0062399999999999999 -0.1032" quat="1 0 0 0">
                  <joint name="left_shoulder_yaw_joint" type="hinge" axis="0 0 1" range="-2.6179999999999999 2.6179999999999999" limited="true" armature="0.01" damping="0" frictionloss="0"/>
                  <inertial pos="0.010773 -0.0029489999999999998 -0.072009000000000004" mass="0.73399999999999999" fullinertia="0.00099879999999999999 0.0010605 0.00043540000000000001 7.9000000000000006e-06 0.00014119999999999999 -2.8600000000000001e-05"/>
                  <geom name="left_shoulder_yaw_link_c0" type="capsule" size="0.035000000000000003 0.032882366099999998" pos="0.0050000000000000001 0 -0.042500000000000003" quat="0.076250579075428315 0 0.99708868672283202 0"/>
                  <body name="left_elbow_link" pos="0.015782999999999998 0 -0.080518000000000006" quat="1 0 0 0">
                    <joint name="left_elbow_joint" type="hinge" axis="0 1 0" range="-1.0471999999999999 2.0943999999999998" limited="true" armature="0.01" damping="0" frictionloss="0"/>
                    <inertial pos="0.064956 0.0044539999999999996 -0.010062" mass="0.59999999999999998" fullinertia="0.00028909999999999998 0.00041520000000000001 0.00041970000000000001 6.5300000000000002e-05 1.7200000000000001e-05 -5.5999999999999997e-06"/>
                    <geom name="left_elbow_link_c0" type="capsule" size="0.029999999999999999 0.045287967499999998" pos="0.044999999999999998 0.001 -0.0050000000000000001" quat="0.66689039966293195 -0.0082775671460112703 0.74507300565348411 0.0074089787448393214"/>
                    <body name="left_wrist_roll_link" pos="0.10000000000000001 0.00188791 -0.01" quat="1 0 0 0">
                      <joint name="left_wrist_roll_joint" type="hinge" axis="1 0 0" range="-1.9722220500000001 1.9722220500000001" limited="true" armature="0.0050000000000000001" damping="0" frictionloss="0"/>
                      <inertial pos="0.017139447799999999 0.00053759094000000005 4.8864000000000001e-07" mass="0.085444980000000004" fullinertia="4.8215440199999998e-05 3.7228990900000003e-05 5.48210654e-05 -4.2451102099999998e-06 5.1059899999999997e-09 -1.2352500000000001e-09"/>
                      <body name="left_wrist_pitch_link" pos="0.037999999999999999 0 0" quat="1 0 0 0">
                        <joint name="left_wrist_pitch_joint" type="hinge" axis="0 1 0" range="-1.61442956 1.61442956" limited="true" armature="0.0050000000000000001" damping="0" frictionloss="0"/>
                        <inertial pos="0.0229998984 -0.00111685314 -0.0011165809599999997" mass="0.48404955999999999" fullinertia="0.000165796463 0.00042954057399999999 0.000429536977 -1.23120675e-05 1.2316991900000001e-05 8.1417711999999998e-07"/>
                        <geom name="left_wrist_pitch_link_c0" type="capsule" size="0.028000000000000001 0.025000000000000001" pos="0.025000000000000001 0 0" quat="0.70710678005337235 0 0.70710678231972268 0"/>
                        <body name="left_wrist_yaw_link" pos="0.045999999999999999 0 0" quat="1 0 0 0">
                          <joint name="left_wrist_yaw_joint" type="hinge" axis="0 0 1" range="-1.61442956 1.61442956" limited="true" armature="0.0050000000000000001" damping="0" frictionloss="0"/>
                          <inertial pos="0.070824430199999996 0.000191745291 0.0016174161400000001" mass="0.25457647" fullinertia="0.00015044517899999999 0.00064311326899999996 0.000560113948 3.7602754099999998e-05 -2.9549415900000002e-06 3.7754842400000001e-06"/>
                          <geom name="left_wrist_yaw_link_c0" type="capsule" size="0.029999999999999999 0.050000000000000003" pos="0.050000000000000003 0 0" quat="0.70710678005337235 0 0.70710678231972268 0"/>
                        </body>
                      </body>
                    </body>
                  </body>
                </body>
              </body>
            </body>
            <body name="right_shoulder_pitch_link" pos="0.0039563000000000003 -0.10020999999999999 0.24778" quat="0.99026407437221964 -0.1392014837428143 1.3872204401988457e-05 9.8686838424204382e-05">
              <joint name="right_shoulder_pitch_joint" type="hinge" axis="0 1 0" range="-3.0891999999999999 2.6703999999999999" limited="true" armature="0.01" damping="0" frictionloss="0"/>
              <inertial pos="0 -0.035892 -0.011627999999999999" mass="0.71799999999999997" fullinertia="0.00042910000000000002 0.00045300000000000001 0.00042299999999999998 9.2e-06 6.3999999999999997e-06 -2.26e-05"/>
              <body name="right_shoulder_roll_link" pos="0 -0.037999999999999999 -0.013831" quat="0.99026825525484097 0.13917177384273469 0 0">
                <joint name="right_shoulder_roll_joint" type="hinge" axis="1 0 0" range="-2.2515000000000001 1.5882000000000001" limited="true" armature="0.01" damping="0" frictionloss="0"/>
                <inertial pos="-0.00022700000000000002 -0.0072699999999999996 -0.063242999999999994" mass="0.64300000000000002" fullinertia="0.0006177 0.0006912 0.00038939999999999998 9.9999999999999995e-07 8.6999999999999997e-06 5.3000000000000001e-06"/>
                <geom name="right_shoulder_roll_link_c0" type="capsule" size="0.029999999999999999 0.014999999999999999" pos="-0.0040000000000000001 -0.0060000000000000001 -0.052999999999999999" quat="1 0 0 0"/>
                <body name="right_shoulder_yaw_link" pos="0 -0.0062399999999999999 -0.1032" quat="1 0 0 0">
                  <joint name="right_shoulder_yaw_joint" type="hinge" axis="0 0 1" range="-2.6179999999999999 2.6179999999999999" limited="true" armature="0.01" damping="0" frictionloss="0"/>
                  <inertial pos="0.010773 0.0029489999999999998 -0.072009000000000004" mass="0.73399999999999999" fullinertia="0.00099879999999999999 0.0010605 0.00043540000000000001 -7.9000000000000006e-06 0.00014119999999999999 2.8600000000000001e-05"/>
                  <geom name="right_shoulder_yaw_link_c0" type="capsule" size="0.035000000000000003 0.032882366099999998" pos="0.0050000000000000001 0 -0.042500000000000003" quat="0.076250579075428315 0 0.99708868672283202 0"/>
                  <body name="right_elbow_link" pos="0.015782999999999998 0 -0.080518000000000006" quat="1 0 0 0">
                    <joint name="right_elbow_joint" type="hinge" axis="0 1 0" range="-1.0471999999999999 2.0943999999999998" limited="true" armature="0.01" damping="0" frictionloss="0"/>
                    <inertial pos="0.064956 -0.0044539999999999996 -0.010062" mass="0.59999999999999998" fullinertia="0.00028909999999999998 0.00041520000000000001 0.00041970000000000001 -6.5300000000000002e-05 1.7200000000000001e-05 5.5999999999999997e-06"/>
                    <geom name="right_elbow_link_c0" type="capsule" size="0.029999999999999999 0.045287967499999998" pos="0.044999999999999998 -0.001 -0.0050000000000000001" quat="0.66689039966293195 0.0082775671460112703 0.74507300565348411 -0.0074089787448393214"/>
                    <body name="right_wrist_roll_link" pos="0.10000000000000001 -0.00188791 -0.01" quat="1 0 0 0">
                      <joint name="right_wrist_roll_joint" type="hinge" axis="1 0 0" range="-1.9722220500000001 1.9722220500000001" limited="true" armature="0.0050000000000000001" damping="0" frictionloss="0"/>
                      <inertial pos="0.017139447799999999 -0.00053759094000000005 4.8864000000000001e-07" mass="0.085444980000000004" fullinertia="4.8215440199999998e-05 3.7228990900000003e-05 5.48210654e-05 4.2451102099999998e-06 5.1059899999999997e-09 1.2352500000000001e-09"/>
                      <body name="right_wrist_pitch_link" pos="0.037999999999999999 0 0" quat="1 0 0 0">
                        <joint name="right_wrist_pitch_joint" type="hinge" axis="0 1 0" range="-1.61442956 1.61442956" limited="true" armature="0.0050000000000000001" damping="0" frictionloss="0"/>
                        <inertial pos="0.0229998984 0.00111685314 -0.0011165809599999997" mass="0.48404955999999999" fullinertia="0.000165796463 0.00042954057399999999 0.000429536977 1.23120675e-05 1.2316991900000001e-05 -8.1417711999999998e-07"/>
                        <geom name="right_wrist_pitch_link_c0" type="capsule" size="0.028000000000000001 0.025000000000000001" pos="0.025000000000000001 0 0" quat="0.70710678005337235 0 0.70710678231972268 0"/>
                        <body name="right_wrist_yaw_link" pos="0.045999999999999999 0 0" quat="1 0 0 0">
                          <joint name="right_wrist_yaw_joint" type="hinge" axis="0 0 1" range="-1.61442956 1.61442956" limited="true" armature="0.0050000000000000001" damping="0" frictionloss="0"/>
                          <inertial pos="0.070824430199999996 -0.000191745291 0.0016174161400000001" mass="0.25457647" fullinertia="0.00015044517899999999 0.00064311326899999996 0.000560113948 -3.7602754099999998e-05 -2.9549415900000002e-06 -3.7754842400000001e-06"/>
                          <geom name="right_wrist_yaw_link_c0" type="capsule" size="0.029999999999999999 0.050000000000000003" pos="0.050000000000000003 0 0" quat="0.70710678005337235 0 0.70710678231972268 0"/>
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
</mujoco>
