"""Repository-wide pytest configuration (see pytest.ini)."""

import os

# Kernels started by nbval inherit this: notebooks skip live-only extras
# (mobilitylab.notebook.guard.running_under_test()).
os.environ["MOBILITYLAB_NO_LIVE"] = "1"

# `python -m mobilitylab` runs the command line when imported: not a test module.
collect_ignore = ["mobilitylab/__main__.py"]
