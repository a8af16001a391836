# The scripted grasp of the simulation core (the default scenario before the closed-loop
# episodes): the female prosthetic hand, carried by a scripted
# forearm, grasps the tomato soup can from the side, lifts it, holds 3 s, rotates it 90 deg
# (palm down, the critical direction) and holds 3 s (thesis 5.2 assessment protocol).
# Every key is optional; see drake_prosthesis/simulation/scenario.py for all fields and defaults.
hand_size: female
object:
  name: tomato_soup_can
  x: 0.0
  y: 0.0
contact_mode: fast
forearm:
  approach: side
  standoff: 0.10
  lift_height: 0.10
  hold_duration: 3.0
  rotate_angle_deg: 90.0
  hold_after_rotate: 3.0
hand:
  thumb_closure: 1.0
  finger_closure: 1.0
outputs:
  plots: true
seed: 0
