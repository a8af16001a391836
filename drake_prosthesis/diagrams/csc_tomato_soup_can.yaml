# CSC episode: a typical synthetic virtual subject grasps the tomato soup can from the side under the
# conventional sequential control (thesis 5.4.2): the user holds the forearm 20 deg off the
# grasp orientation, co-contracts (wrist mode), turns the wrist with a held muscle, co-contracts
# (hand mode), reaches and holds the flexor until the hand holds the object; then lift, hold 3 s, rotate 90 deg, hold 3 s (thesis 5.2).
# A failed grasp gets a second trial. Keys: docs/control.md.
object:
  name: tomato_soup_can
contact_mode: fast
forearm:
  lift_height: 0.10
  hold_duration: 3.0
  rotate_angle_deg: 90.0
episode:
  scheme: csc
  approach: side
  subject: typical
  csc_forearm_roll_deg: 20.0
  max_attempts: 2
seed: 0
