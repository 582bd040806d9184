"""The analyses: Grübler's formula (4.1)-(4.5), generic, instantaneous (rank) and
finite (local) mobility, instant centres, bar frameworks and the combined report.

Imports only :mod:`mobilitylab.core`.
"""
