"""Drawings (matplotlib) and 3-D models (trimesh) of the mechanisms: the only layer
that imports matplotlib or trimesh.
"""
