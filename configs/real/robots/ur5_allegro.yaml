# A UR5 arm with a right Allegro hand on its tool flange: two URDFs of two vendors composed into one robot
# (6 + 16 joints), both as example-robot-data 6.0.0 (BSD-3) ships them; tools/setup.sh installs that package
# into the build and links its share folder at build/robot-packages. The hand's names get the prefix
# `allegro_`; its palm sits on tool0 (z out of the flange), turned so that the fingers point along it.
urdf: package://example-robot-data/robots/ur_description/urdf/ur5_robot.urdf
package_paths: [../../../build/robot-packages]
attach:
  - urdf: package://example-robot-data/robots/allegro_hand_description/urdf/allegro_right_hand.urdf
    to: tool0
    xyz: [0, 0, 0.095]
    rpy: [0, 0, 0]
    prefix: allegro_
groups:
  arm: {from: base_link, to: tool0}
  index: {from: allegro_palm_link, to: allegro_link_3.0_tip}
  middle: {from: allegro_palm_link, to: allegro_link_7.0_tip}
  thumb: {from: allegro_palm_link, to: allegro_link_15.0_tip}
  # Memo section 7, the wrist as part of the hand: the shoulder and elbow position the hand, which is the
  # UR5's wrist (3 joints) and the index finger (configs/beyond/wrist_in_hand_ur5_allegro.yaml).
  proximal: {from: base_link, to: forearm_link}
  wrist_index: {from: forearm_link, to: allegro_link_3.0_tip}
