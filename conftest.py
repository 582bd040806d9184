"""Repository-wide pytest configuration (see pytest.ini).

* The checkout under test comes first on every import path: this process's
  ``sys.path`` and ``PYTHONPATH``, which the notebook kernels started by nbval
  and the subprocesses of the CLI tests inherit.  So a notebook test checks this
  checkout even when an editable install of ``mobilitylab`` points elsewhere
  (``tests/test_checkout.py`` proves it by asking a kernel).
* ``MOBILITYLAB_NO_LIVE=1``: notebooks skip live-only extras
  (:func:`mobilitylab.notebook.guard.running_under_test`).
* Hypothesis runs the ``ci`` profile (derandomised, no example database, a
  deadline) unless ``HYPOTHESIS_PROFILE`` names another one (``dev``: random
  examples, more of them, still no database in the repository).
"""

import os
import sys
import tempfile
from datetime import timedelta
from pathlib import Path

from hypothesis import HealthCheck, settings
from hypothesis.configuration import set_hypothesis_home_dir

ROOT = Path(__file__).resolve().parent


def _checkout_first(path: str) -> str:
    """``path`` (an os.pathsep-separated list) with this checkout first and only once."""
    rest = [p for p in path.split(os.pathsep) if p and Path(p).resolve() != ROOT]
    return os.pathsep.join([str(ROOT), *rest])


os.environ["PYTHONPATH"] = _checkout_first(os.environ.get("PYTHONPATH", ""))
if not sys.path or Path(sys.path[0] or ".").resolve() != ROOT:
    sys.path.insert(0, str(ROOT))

# Kernels started by nbval inherit this: notebooks skip live-only extras.
os.environ["MOBILITYLAB_NO_LIVE"] = "1"

# Hypothesis: the same examples on every run, nothing written to .hypothesis/,
# and a deadline generous enough for a shared 2-core machine (it catches hangs
# and accidental quadratic work, not noise).
settings.register_profile(
    "ci", derandomize=True, database=None, deadline=timedelta(seconds=5),
    print_blob=True, suppress_health_check=[HealthCheck.too_slow])
settings.register_profile(
    "dev", derandomize=False, database=None, deadline=timedelta(seconds=5), max_examples=300)
# Hypothesis also caches constants it finds in the source: keep that out of the checkout.
if not os.environ.get("HYPOTHESIS_STORAGE_DIRECTORY"):
    set_hypothesis_home_dir(Path(tempfile.gettempdir()) / "mobilitylab-hypothesis")
settings.load_profile(os.environ.get("HYPOTHESIS_PROFILE", "ci"))

# `python -m mobilitylab` runs the command line when imported: not a test module.
collect_ignore = ["mobilitylab/__main__.py"]
