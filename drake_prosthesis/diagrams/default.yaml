# The default scenario of `make demo`: a closed-loop SAC episode. A typical synthetic virtual
# subject wearing the female prosthetic hand grasps the tomato soup can from the side under the
# semi-autonomous control (thesis 5.4.1): EMG command -> palm image -> recognition -> side-grasp
# suggestion (hand rolled beyond 15 deg) -> EMG command (accept) -> preshape from the human grasp
# database -> the palm distance sensor triggers the closing -> constant grasp force; then lift,
# hold 3 s, rotate 90 deg (palm down, the critical direction) and hold 3 s (thesis 5.2).
# The scripted grasp of the simulation core is drake_prosthesis/diagrams/scripted_grasp.yaml.
# Every key is optional; see drake_prosthesis/simulation/scenario.py and docs/control.md.
hand_size: female
object:
  name: tomato_soup_can
  x: 0.0
  y: 0.0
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
outputs:
  plots: true
seed: 0
