# SAP episode: a typical synthetic virtual subject grasps the tomato soup can from the side under the
# hybrid semi-autonomous preshaping (thesis 5.4.2): as SAC, but the closing advances only
# while the flexor is held and pauses when it is released; then lift, hold 3 s, rotate 90 deg, hold 3 s (thesis 5.2).
# A failed grasp gets a second trial. Keys: docs/control.md.
object:
  name: tomato_soup_can
contact_mode: fast
forearm:
  lift_height: 0.10
  hold_duration: 3.0
  rotate_angle_deg: 90.0
episode:
  scheme: sap
  approach: side
  subject: typical
  max_attempts: 2
seed: 0
