# The environment of every rule when run with --use-conda (otherwise: the active Python, where
# `pip install -e ".[workflow]"` put granular-rt).
channels:
  - conda-forge
dependencies:
  - python=3.11
  - pip
  - pip:
      - -e ../..
