"""The analysis's defaults, one home for the library, the CLI and the workflow (which reads
them through :mod:`granular_rt.sweep`; the sweep schema's defaults are tested to match)."""

__all__ = [
    "BAND",
    "THRESHOLD",
    "N_BOOT",
    "WINDOW_BELOW",
    "WINDOW_ABOVE",
    "FRONT_FALL",
    "FRONT_JUMP",
    "TOP_BAND",
    "BAND_FILL",
]

BAND = 10.0  # [d] band under the detachment front whose row means are the profile
THRESHOLD = 0.5  # the front: this fraction of the pack's solid fraction
N_BOOT = 100  # bootstrap resamples of the replicates (the statistical errors)
WINDOW_BELOW = 25.0  # [d] rows a reduced field keeps under the front
WINDOW_ABOVE = 5.0  # [d] ... and over it
FRONT_FALL = 5.0  # [d] a front this far below its highest rise has ended (the pack sliding)
FRONT_JUMP = 25.0  # [d] ... or one jumping this far up in a record (the pack broken through)
TOP_BAND = 20.0  # [d] the pack's top rows whose emptying ends its hanging from the lid
BAND_FILL = 0.75  # a run's fit starts once its band holds this fraction of its usual solid fraction
