"""What granular-rt keeps of the runs written before runs had identities (``checkpoint 2``,
no identity line in ``config.yaml``): :func:`adopt` gives one an identity, so that it can be
resumed, reading its config with :func:`legacy_config`.

This module goes once no run of that kind is in use: every run of the first release has an
identity, and its config.yaml holds every key.
"""

from __future__ import annotations

import json
from collections.abc import Mapping
from pathlib import Path

import netCDF4
import numpy as np
import yaml

from .atomic import atomic_path, write_text
from .checkpoint import FORMAT
from .config import Config, ConfigError, config_yaml, load_config
from .errors import FileError
from .identity import RunIdentity, identity_config
from .io import read_attrs
from .rundir import RunDirectory, RunLock

__all__ = ["adopt", "legacy_config", "LEGACY_FORMAT", "KEYS_ADDED_LATER"]

LEGACY_FORMAT = "granular-rt checkpoint 2"
#: keys added after runs were made, with the behaviour those runs had: a legacy run's
#: config.yaml written before a key existed reads with its old value, not the key's default
KEYS_ADDED_LATER = {
    ("numerics", "coupling_predictor"): "hold",
    ("numerics", "coupling_force_measure"): "cells",
}


def legacy_config(source) -> Config:
    """A legacy run's config (its config.yaml, or that as a mapping), the keys added since
    it was written set to the behaviour it was run with (:data:`KEYS_ADDED_LATER`)."""
    raw = source if isinstance(source, Mapping) else yaml.safe_load(Path(source).read_text())
    if not isinstance(raw, Mapping):
        raise ConfigError(f"{source}: not a run's config (the top level is no mapping)")
    data = {k: dict(v) if isinstance(v, Mapping) else v for k, v in raw.items()}
    for (section, key), old in KEYS_ADDED_LATER.items():
        if isinstance(data.get(section), dict) and key not in data[section]:
            data[section][key] = old
    return load_config(data)


def _records_config(path: Path) -> dict:
    """The config a record file was written with, as identity_config gives it."""
    attrs = read_attrs(path)
    try:
        return identity_config(legacy_config(json.loads(attrs["config_json"])))
    except (KeyError, ValueError, ConfigError):
        raise FileError(f"{path}: records without a readable config_json") from None


def adopt(run_dir: Path) -> RunIdentity:
    """Give a run directory of the legacy format an identity: its config.yaml, its
    checkpoint and its record files must agree (the same config, except what a resume may
    change; the checkpoint's grain count; records for every one the checkpoint counts),
    which is all that can be checked: the files are taken to be one run's. Safe to repeat
    after an interruption (the same identity is written again)."""
    files = RunDirectory(run_dir)
    if not files.config.exists():
        raise FileError(f"{run_dir}: not a run directory (no config.yaml)")
    lock = RunLock(run_dir).acquire()
    try:
        load_config(files.config)  # (a file that loads as a config at all)
        cfg = legacy_config(files.config)
        try:
            with np.load(files.checkpoint, allow_pickle=False) as z:
                arrays = {k: z[k] for k in z.files}
            meta = json.loads(str(arrays.pop("meta")))
        except FileNotFoundError:
            raise FileError(f"{files.checkpoint}: no checkpoint; nothing to adopt") from None
        except (OSError, ValueError, KeyError):
            raise FileError(f"{files.checkpoint}: not a readable checkpoint") from None
        if meta.get("format") != LEGACY_FORMAT:
            raise FileError(
                f"{files.checkpoint}: a '{meta.get('format')}', not a '{LEGACY_FORMAT}': "
                "only runs written before identities are adopted"
            )
        grains = int(arrays["dem/pos"].shape[0])
        try:
            identity = RunIdentity.of_config_file(files.config)  # (an interrupted adopt)
            identity.check_config(cfg, files.config)
        except FileError:
            identity = RunIdentity.new(cfg, grains)
        if identity.grains != grains:
            raise FileError(f"{files.checkpoint}: {grains} grains, config.yaml says otherwise")
        own = identity_config(cfg)
        records = [(files.fields_ckpt, meta["n_field_records"]), (files.fields, None)]
        if cfg.output.grains_interval is not None:
            records += [(files.grains_ckpt, meta["n_grain_records"]), (files.grains, None)]
        for path, need in records:
            if not path.exists():
                if need:
                    raise FileError(f"{path}: missing; the checkpoint counts {need} records")
                continue
            if _records_config(path) != own:
                raise FileError(f"{path}: records of another config than config.yaml's")
            with netCDF4.Dataset(path, "a") as ds:
                if need is not None and len(ds.dimensions["time"]) < need:
                    raise FileError(f"{path}: fewer records than the checkpoint's {need}")
                ds.setncatts(identity.attrs())
        meta.update(format=FORMAT, run=identity.meta(cfg))
        with atomic_path(files.checkpoint) as tmp:
            np.savez(tmp, meta=np.array(json.dumps(meta)), **arrays)
        write_text(files.config, identity.header() + config_yaml(cfg))
        return identity
    finally:
        lock.release()
