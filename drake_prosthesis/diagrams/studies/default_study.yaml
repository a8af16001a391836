# A small virtual user study (thesis 5.4.2 design, scaled down): finishes in a few minutes on
# 2 cores. drake-prosthesis study run default_study --out out/study/default
# Subjects are synthetic virtual subjects; results are simulated, not the thesis' human data.
name: default
seed: 0
subjects:
  count: 3
  seed: 0
objects: [tomato_soup_can, apple]   # soup can: top and side grasp; apple: top only
approaches: [top, side]
schemes: [csc, sac, sap]
scheme_order: counterbalanced       # balanced Latin square over subjects
object_order: random                # per subject, the same for all its schemes
practice:
  enabled: false                    # the thesis practises 1 min per scheme; off to stay small
max_attempts: 2                     # a second trial after a failed grasp
contact_mode: fast
attempt_timeout_s: 30.0
recognizer: confusion               # the palm CNN's measured confusion (recognizer_accuracy: 1.0: ideal)
episode_options:
  # CSC: the user holds the forearm 20 deg off the grasp orientation and turns the hand back in
  # wrist mode (two co-contraction mode switches), as the thesis' CSC grasps need wrist rotation
  # and finger closing in sequence; SAC/SAP compensate the wrist themselves.
  csc_forearm_roll_deg: 20.0
