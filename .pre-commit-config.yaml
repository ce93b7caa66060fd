# pre-commit install   (once per clone; pip install -e ".[dev]" installs pre-commit)
# pre-commit run --all-files
repos:
  - repo: local
    hooks:
      # the versions pip installed (.[dev]), so that CI and every clone check alike
      - id: ruff
        name: ruff check
        entry: ruff check --force-exclude
        language: system
        types_or: [python, pyi]
      - id: ruff-format
        name: ruff format
        entry: ruff format --check --force-exclude
        language: system
        types_or: [python, pyi]
      - id: snakefmt
        name: snakefmt
        entry: snakefmt --check
        language: system
        files: (^Snakefile$|\.smk$)
