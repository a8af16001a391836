# SAP episode: a typical synthetic virtual subject grasps the mustard bottle from the side under the
# hybrid semi-autonomous preshaping (thesis 5.4.2): as SAC, but the closing advances only
# while the flexor is held and pauses when it is released; then lift, hold 3 s, rotate 90 deg, hold 3 s (thesis 5.2).
# A failed grasp gets a second trial. Keys: docs/control.md.
# KNOWN FAILURE (docs/physics.md): at the database's 'normal' grasp force (20 N) the 603 g bottle
# is held with every finger contact at the friction limit from the start, so it slips out when
# rotated, at 0.5, 1 and 2 ms alike; at 35 N it stays in the hand at all three (SAC 4/4, SAP 3/4). The levels are
# not the thesis'; a grasp force that accounts for the object's weight is the open fix.
object:
  name: mustard_bottle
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
