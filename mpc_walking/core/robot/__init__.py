"""
The robot: its model from the URDF (the only Pinocchio import) and its leg chains.

Below both the legs and the estimation, which use it; it imports neither.
"""
