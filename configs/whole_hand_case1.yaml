# The memo's whole hand (section 4.6; no figure in the memo), case 1: the Puma 560 with the Salisbury
# hand (15 joints) holds an object with three fingertips, x = [object pose; d12, d23, d31] (eq. 23), and
# moves it 5 mm and turns it 0.02 rad with the joints of the hand only (P_H, alpha1 = 1 throughout).
# The object is the grasp triangle's frame (centroid of the fingertips, e1 along p2 - p1, e3 normal to
# the triangle): the memo's rigid grasp without slip; the plant simulates the robot, not the object.
name: whole_hand_case1
robot: robots/puma560_salisbury.yaml
# A grasp posture: the wrist in front of the Puma, the three fingers curled towards each other.
initial_q: [0.1, 0.6, -2.4, 0.1, 0.6, 0.2, 0.2, 0.4, 0.8, -0.2, 0.4, 0.8, 0.0, 0.5, 0.9]
task:
  type: whole_hand
  hand_frame: palm
  fingers:
    - {group: finger1, frame: f1_tip}
    - {group: finger2, frame: f2_tip}
    - {group: thumb, frame: thumb_tip}
trajectory:
  start_time: 0.2
  duration: 1.0
  displacement: [0.0028868, -0.0028868, 0.0028868]  # m: 5 mm along (1, -1, 1)/sqrt(3)
  rotation: [0.0141421, 0.0141421, 0.0]             # rad: 0.02 about (1, 1, 0)/sqrt(2)
controller:
  scheme: hand_arm
  period: 0.005
  arm_group: arm
  hand_group: hand
  gain: adaptive
  feed_forward: true
  schedule:
    behaviour: hand_only
plant:
  dt: 0.001
run:
  duration: 5.0
