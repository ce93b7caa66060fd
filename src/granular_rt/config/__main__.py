"""python -m granular_rt.config: the configuration reference, as Markdown (docs/config.md)."""

from .loading import reference_markdown

print(reference_markdown(), end="")
