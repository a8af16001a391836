# SAC episode: a typical synthetic virtual subject grasps the potted meat can from the side under the
# semi-autonomous control (thesis 5.4.1): EMG command -> image -> suggestion (side: the hand
# rolled beyond 15 deg) -> EMG command (accept) -> preshape -> the palm distance sensor triggers
# the closing -> constant grasp force; then lift, hold 3 s, rotate 90 deg, hold 3 s (thesis 5.2).
# A failed grasp gets a second trial. Keys: docs/control.md.
object:
  name: potted_meat_can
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
