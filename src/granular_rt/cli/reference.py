"""python -m granular_rt.cli.reference: the command-line reference, as Markdown (docs/cli.md)."""

from .parser import reference_markdown

print(reference_markdown(), end="")
