"""The bottom layer: errors, input checks, linear algebra, screws, kinematics,
the joint registry, the mechanism model and mechanism files.

Nothing here imports another layer of :mod:`mobilitylab`.
"""
