"""mobilitylab: the degree of freedom (mobility) of mechanisms.

After Chapter 4 of J. Wittenburg, *Kinematics: Theory and Applications*
(Springer, 2016).  The main entry points:

* :class:`~mobilitylab.model.Mechanism` and :class:`~mobilitylab.model.Joint`: the model;
* :func:`~mobilitylab.io.load`: read a mechanism file;
* :func:`~mobilitylab.analysis.analyze`: every count at once;
* :func:`~mobilitylab.grubler.grubler`, :func:`~mobilitylab.generic.generic_mobility`,
  :func:`~mobilitylab.instantaneous.instantaneous_mobility`: the single analyses;
* :func:`~mobilitylab.catalogue.build`: the named mechanisms of the book.
"""

from .analysis import analyze
from .errors import MechanismError, MechanismFileError
from .generic import generic_mobility
from .grubler import grubler, grubler_of
from .instantaneous import instantaneous_mobility
from .io import load
from .model import Joint, Mechanism

__all__ = ["Joint", "Mechanism", "MechanismError", "MechanismFileError", "analyze", "generic_mobility",
           "grubler", "grubler_of", "instantaneous_mobility", "load"]
__version__ = "0.1.0"
