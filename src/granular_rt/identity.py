"""A run's identity: what makes a run directory's files its own (``docs/runs.md``).

A run has an id, a random UUID drawn when it starts, and an identity digest: the SHA-256 of
its configuration without the keys a resume may change (:data:`RESUMABLE`) and its end
(:data:`END`, which ``grt resume --t-end`` moves), the checkpoint format and its grain count.
``config.yaml``'s first line, every checkpoint's meta and the record files' attributes carry
both. A resume refuses a ``config.yaml`` whose digest is not the run's (naming the keys that
changed) or whose end is not its checkpoint's, and a checkpoint or record file of another run.
"""

from __future__ import annotations

import hashlib
import json
import re
import uuid
from dataclasses import dataclass
from pathlib import Path

from .checkpoint import FORMAT
from .config import Config, config_to_dict
from .errors import FileError

__all__ = ["RESUMABLE", "RunIdentity", "identity_config"]

#: (section, key) of config.yaml a resume may take changed: what the run computes does not
#: depend on them (the thread count changes the bits, not the physics: docs/design.md)
RESUMABLE = (("numerics", "threads"), ("output", "checkpoint_interval"))
#: the run's end: moved only by ``grt resume --t-end``, which rewrites config.yaml itself
END = ("run", "t_end")

_HEADER = re.compile(
    r"# granular-rt run ([0-9a-f]{32}): (\d+) grains, identity sha256:([0-9a-f]{64})\s*$"
)


def identity_config(cfg: Config) -> dict:
    """The configuration as a dict, without the :data:`RESUMABLE` keys and :data:`END`."""
    data = config_to_dict(cfg)
    for section, key in (*RESUMABLE, END):
        data.get(section, {}).pop(key, None)
    return data


def _digest(cfg: Config, grains: int) -> str:
    text = json.dumps(
        {"config": identity_config(cfg), "format": FORMAT, "grains": int(grains)}, sort_keys=True
    )
    return hashlib.sha256(text.encode()).hexdigest()


def _changed(a: dict, b: dict) -> list[str]:
    return [
        f"{section}.{key}"
        for section in sorted(set(a) | set(b))
        for key in sorted(set(a.get(section, {})) | set(b.get(section, {})))
        if a.get(section, {}).get(key) != b.get(section, {}).get(key)
    ]


@dataclass(frozen=True)
class RunIdentity:
    """A run's id, its grain count and its identity digest (module docstring)."""

    run_id: str
    grains: int
    digest: str

    @classmethod
    def new(cls, cfg: Config, grains: int) -> RunIdentity:
        return cls(uuid.uuid4().hex, int(grains), _digest(cfg, grains))

    def header(self) -> str:
        """config.yaml's first line."""
        grains, digest = self.grains, self.digest
        return f"# granular-rt run {self.run_id}: {grains} grains, identity sha256:{digest}\n"

    @classmethod
    def of_config_file(cls, path: Path) -> RunIdentity:
        """The identity in a run's config.yaml (its first line); FileError if it has none."""
        with open(path, encoding="utf-8", errors="replace") as f:
            first = f.readline(512)
        m = _HEADER.match(first)
        if m is None:
            raise FileError(
                f"{path}: its first line is not a granular-rt run's identity: a config.yaml "
                "that no run wrote, or a run's from before runs had identities ('grt adopt "
                f"{path.parent}' checks that run's files and gives it one)"
            )
        return cls(m[1], int(m[2]), m[3])

    def meta(self, cfg: Config) -> dict:
        """What a checkpoint's meta holds of the run (its config, to name what changed)."""
        return {
            "id": self.run_id,
            "grains": self.grains,
            "identity": self.digest,
            "config": identity_config(cfg),
            "t_end": cfg.run.t_end,
        }

    def check_config(self, cfg: Config, path: Path, original: dict | None = None) -> None:
        """Refuse ``cfg`` (loaded from ``path``) unless it is this run's, except in
        :data:`RESUMABLE`; ``original``: the run's config as a checkpoint holds it (names
        the keys that changed)."""
        if _digest(cfg, self.grains) == self.digest:
            return
        keys = _changed(original, identity_config(cfg)) if original is not None else []
        what = f"in {', '.join(keys[:5])}{', ...' if len(keys) > 5 else ''}" if keys else ""
        may = ", ".join(f"{s}.{k}" for s, k in RESUMABLE)
        raise FileError(
            f"{path}: differs from the run's own config {what}".rstrip()
            + f" (a resume may take changed only {may}, and the end moves with 'grt resume "
            "--t-end'); put the run's values back, or simulate the new config in a new "
            "directory"
        )

    @staticmethod
    def check_end(cfg: Config, meta: dict, path: Path) -> None:
        """Refuse a config.yaml whose run.t_end is not the end its checkpoint ran to."""
        end = meta["run"]["t_end"]
        if cfg.run.t_end != end:
            raise FileError(
                f"{path}: run.t_end = {cfg.run.t_end:g} s is not the run's end ({end:g} s, "
                f"its checkpoint's); move the end with 'grt resume {path.parent} --t-end "
                f"{cfg.run.t_end:g}'"
            )

    def check_checkpoint(self, meta: dict, n_grains: int, path: Path) -> None:
        """Refuse a checkpoint that is not this run's."""
        run = meta.get("run") or {}
        if run.get("id") != self.run_id or run.get("identity") != self.digest:
            raise FileError(
                f"{path}: not this run's checkpoint (it is run {run.get('id', 'unknown')}'s, "
                f"the directory's config.yaml is run {self.run_id}'s); a run directory's "
                "files must all be its own"
            )
        if n_grains != self.grains:
            raise FileError(
                f"{path}: holds {n_grains} grains, the run has {self.grains}; it is not this "
                "run's checkpoint"
            )

    def check_records(self, attrs: dict, path: Path) -> None:
        """Refuse a record file (``attrs``: its global attributes) of another run."""
        if attrs.get("run_id") != self.run_id:
            raise FileError(
                f"{path}: not this run's records (run {attrs.get('run_id', 'unknown')}'s, the "
                f"directory's config.yaml is run {self.run_id}'s); a run directory's files "
                "must all be its own"
            )

    def attrs(self) -> dict:
        """The record files' attributes."""
        return {"run_id": self.run_id, "run_identity": self.digest}
