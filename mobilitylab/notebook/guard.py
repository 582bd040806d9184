"""Telling a batch run (pytest, nbval, the book build) from a reader's kernel.
"""

from __future__ import annotations

import os
import sys

#: Words in the command line of a kernel's parent process that mark a batch run
#: (pytest/nbval, ``jupyter-book build``, nbconvert/nbclient, papermill).
_BATCH_PARENTS = ("pytest", "nbval", "jupyter-book", "jupyter_book", "nbconvert", "nbclient", "papermill")


def _parent_command_line() -> str:
    """Command line of the parent process ('' where /proc is not available)."""
    try:
        with open(f"/proc/{os.getppid()}/cmdline", "rb") as f:
            return f.read().replace(b"\0", b" ").decode(errors="replace")
    except OSError:
        return ""


def running_under_test() -> bool:
    """Tell whether code runs in a batch run rather than for a reader.

    Chapters use it to skip live-only extras (for example long animation
    loops, or ``interact`` callbacks that need a kernel) when the notebook is
    executed by pytest / nbval or by the book build, where nobody watches and
    such loops would only cost time (or never end).

    Returns
    -------
    bool
        True if the environment variable ``MOBILITYLAB_NO_LIVE`` is ``"1"``
        (the repository's ``conftest.py`` sets it for every pytest run; kernels
        inherit it), if pytest runs in this very process, or if this is a
        kernel whose parent process is pytest, ``jupyter-book``, nbconvert,
        nbclient or papermill (read from ``/proc``; Linux only).  False in a
        kernel started by Jupyter for a reader.

    Examples
    --------
    >>> running_under_test()  # doctests run under pytest
    True
    """
    if os.environ.get("MOBILITYLAB_NO_LIVE", "") == "1":
        return True
    if "PYTEST_CURRENT_TEST" in os.environ or "pytest" in sys.modules:
        return True
    parent = _parent_command_line()
    return any(word in parent for word in _BATCH_PARENTS)


