# Jupyter Book 1.x configuration (2.x cannot build offline: keep jupyter-book<2).
# Strict build, as in CI:  jupyter-book build . -W -n --keep-going
title: "mobilitylab: the degree of freedom of mechanisms"
author: The mobilitylab authors
copyright: "2025"
logo: ""

# Build only what _toc.yml lists; keep the library, tests and vendored files out.
only_build_toc_files: true
exclude_patterns:
  - _build
  - _vendor
  - _ext
  - .ci
  - .git
  - .pytest_cache
  - tests
  - benchmarks
  - mobilitylab
  - mobilitylab.egg-info
  - README.md
  - "venv*"
  - ".venv*"
  - node_modules
  - "**.ipynb_checkpoints"

execute:
  execute_notebooks: force   # CI and every build execute all notebooks from scratch
  allow_errors: false        # any cell error fails the build
  stderr_output: warn        # stderr in an output is a warning, i.e. an error under -W
  timeout: 300

parse:
  myst_enable_extensions:
    - dollarmath   # $...$, $$...$$ and labelled $$ ... $$ (eq-label)
    - amsmath      # \begin{align} ... \end{align}
    - colon_fence  # :::{directive}
    - deflist
    - substitution

bibtex_bibfiles:
  - book/references.bib

html:
  favicon: _vendor/favicon.svg   # without one, browsers request /favicon.ico (404)
  use_repository_button: false
  use_edit_page_button: false
  use_issues_button: false
  use_multitoc_numbering: true
  home_page_in_navbar: true

# No Binder, JupyterHub, Colab or Thebe: they need a network. (The download
# button of sphinx-book-theme stays on: notebook pages offer their .ipynb.)
launch_buttons:
  notebook_interface: classic
  binderhub_url: ""
  jupyterhub_url: ""
  colab_url: ""
  deepnote_url: ""
  thebe: false

sphinx:
  # _ext/quiet_kernels.py: kernels started with transport encryption, so none of them
  # writes "Kernel is running over TCP without encryption" into the build output.
  local_extensions:
    quiet_kernels: _ext
  extra_extensions:
    - sphinx_proof
    - sphinx_exercise
    - sphinx-mathjax-offline   # MathJax 3 bundled, math renders offline (module name has hyphens)
    - sphinx.ext.autodoc
    - sphinx.ext.napoleon
  config:
    # Widget JavaScript vendored in _vendor/widgets (see _vendor/widgets/README.md),
    # served as _static/widgets/: sliders work on the website with no network.
    # mobilitylab/notebook/static: package data (three/, the 3-D viewer's three.js), served as _static/three/
    html_static_path: [_vendor, mobilitylab/notebook/static]
    nb_ipywidgets_js:
      widgets/require.js: {}
      widgets/setup.js: {}   # asset path of embed-amd.js + MathJax 3 shim, see the file
      widgets/embed-amd.js:
        data-jupyter-widgets-cdn: "_static/widgets/"
    bibtex_reference_style: author_year
    bibtex_default_style: plain
    # API reference (book/api.md)
    autodoc_default_options:
      members: true
      show-inheritance: true
    autodoc_member_order: bysource
    autodoc_typehints: description
    autodoc_preserve_defaults: true
    napoleon_google_docstring: false
    napoleon_numpy_docstring: true
    napoleon_use_rtype: false
    napoleon_preprocess_types: false  # let the py domain parse tuple[str, ...], str | None
    # Without a network intersphinx cannot resolve third-party types; ignore
    # exactly those (and numpydoc type words), so `-n` still catches our own
    # broken references.
    nitpick_ignore_regex:
      - [py:class, "(numpy|np|numpy\\.typing|npt)(\\..*)?"]
      - [py:class, "(NDArray|ArrayLike|ndarray)(\\[.*\\])?"]
      - [py:class, "(matplotlib|mpl|plt|ipywidgets|widgets|traitlets|sympy|sp|scipy|trimesh|IPython)(\\..*)?"]
      - [py:class, "(optional|array_like|array-like|callable|mapping|sequence|iterable|default.*|shape.*|of|or)"]
      - [py:(class|func|meth|obj|exc|data|mod|attr), "(numpy|matplotlib|ipywidgets|itertools|sympy|scipy|trimesh|IPython)\\..*"]
      - [py:(class|func|obj|exc|mod), "(pathlib|os|io|json|typing|collections\\.abc|numbers|fractions|dataclasses|argparse|enum)(\\..*)?"]
