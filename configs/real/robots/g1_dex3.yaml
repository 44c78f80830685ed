# Unitree G1 (29 joints) with its two Dex3 hands (7 joints each): 43 joints, a tree of legs, waist, two arms
# and two hands, as example-robot-data 6.0.0 (BSD-3) ships it; tools/setup.sh installs that package into the
# build and links its share folder at build/robot-packages. Meshes are package://example-robot-data/... URIs.
urdf: package://example-robot-data/robots/g1_description/urdf/g1_29dof_with_hand_rev_1_0.urdf
package_paths: [../../../build/robot-packages]
groups:
  left_arm: {from: torso_link, to: left_wrist_yaw_link}          # shoulder, elbow and wrist: 7 joints
  left_thumb: {from: left_hand_palm_link, to: left_hand_thumb_2_link}
  left_index: {from: left_hand_palm_link, to: left_hand_index_1_link}
  left_middle: {from: left_hand_palm_link, to: left_hand_middle_1_link}
