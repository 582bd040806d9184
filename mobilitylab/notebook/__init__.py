"""Helpers for the book's notebooks: slider explorers that work on the static
website, animation HTML, glue helpers and the batch-run guard.  The only layer
that imports ipywidgets.
"""
