"""What the MultibodyPlant holds: the prosthetic hand's model, the objects, the forearm mount.

Plain functions and dataclasses (dimensions, SDF writers, plant helpers); no Drake systems.
"""
