# The user study of thesis 5.4.2 at full size, with synthetic virtual subjects: 20 subjects,
# the 12 study objects of the object database, a top and a side grasp wherever the object
# allows both (21 grasps), CSC / SAC / SAP in a counterbalanced crossover order, a practice episode with an
# object outside the study before each scheme, objects in a random order per subject (the same
# for its three schemes), a second trial after a failure. 1320 episodes (60 of them practice): hours
# on a laptop, use --workers or --ray-address. Results are simulated, not the thesis' data.
name: thesis
seed: 0
subjects:
  count: 20
  seed: 0
objects: [study]                    # the twelve objects marked study: true
approaches: [top, side]
schemes: [csc, sac, sap]
scheme_order: counterbalanced
object_order: random
practice:
  enabled: true
  object: wood_block
  approach: top
max_attempts: 2
contact_mode: fast
attempt_timeout_s: 30.0
recognizer: confusion               # the palm CNN's measured confusion (recognizer_accuracy: 1.0: ideal)
episode_options:
  # CSC: the user holds the forearm 20 deg off the grasp orientation and turns the hand back in
  # wrist mode (two co-contraction mode switches), as the thesis' CSC grasps need wrist rotation
  # and finger closing in sequence; SAC/SAP compensate the wrist themselves.
  csc_forearm_roll_deg: 20.0
