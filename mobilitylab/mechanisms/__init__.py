"""Named mechanisms: the catalogue, classic test cases and one module per chapter's
mechanism (the book's equations and values), with the closed-chain model they share.

Imports :mod:`mobilitylab.core` and :mod:`mobilitylab.analysis`; never matplotlib or trimesh.
"""
