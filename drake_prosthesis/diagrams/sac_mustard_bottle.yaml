# SAC episode: a typical synthetic virtual subject grasps the mustard bottle from the side under the
# semi-autonomous control (thesis 5.4.1): EMG command -> image -> suggestion (side: the hand
# rolled beyond 15 deg) -> EMG command (accept) -> preshape -> the palm distance sensor triggers
# the closing -> constant grasp force; then lift, hold 3 s, rotate 90 deg, hold 3 s (thesis 5.2).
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
  scheme: sac
  approach: side
  subject: typical
  max_attempts: 2
seed: 0
