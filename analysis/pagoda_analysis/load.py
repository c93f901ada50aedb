"""Read a pagoda HDF5 result file (docs/hdf5-schema.md) into plain numpy arrays.

Everything is read eagerly into memory and the file is closed again, so the
figure and summary code never holds an HDF5 handle and can be tested with
hand-built objects. /samples is not read: it can be large and no figure here
needs it; its observable names are recorded so callers can tell it exists.
"""

from __future__ import annotations

import os
from dataclasses import dataclass, field
from typing import Optional

import h5py
import numpy as np

#: Schema versions this package knows how to read. A tuple, so it cannot be
#: changed at run time; add a version here only after checking the schema diff.
SUPPORTED_SCHEMA_VERSIONS = (1,)

#: Datasets every /results/<obs> group has in schema 1. `peak` and
#: `time_rms` are optional (output.per_realization) and read separately.
_REQUIRED_OBS_DATASETS = (
    "mean_peak",
    "mean_peak_se",
    "peak_rms",
    "t_peak_rms",
    "mean_time_rms",
    "rms",
    "mean",
)
_OPTIONAL_OBS_DATASETS = ("peak", "time_rms")


class PagodaFileError(Exception):
    """A result file cannot be used: missing, not HDF5, incomplete or of an
    unknown schema. The message is one line meant for the user, which is why the
    command line prints it without a traceback."""


@dataclass(frozen=True)
class Observable:
    """Ensemble statistics of one observable, /results/<obs>."""

    name: str
    units: str
    description: str
    mean_peak: np.ndarray
    mean_peak_se: np.ndarray
    peak_rms: np.ndarray
    t_peak_rms: np.ndarray
    mean_time_rms: np.ndarray
    rms: np.ndarray
    mean: np.ndarray
    peak: Optional[np.ndarray] = None
    time_rms: Optional[np.ndarray] = None


@dataclass(frozen=True)
class PagodaResults:
    """The content of one pagoda result file that the analysis uses.

    `position` keeps the schema's NaN padding; use `positions_of(p)` for the
    actual outriggers of a point.
    """

    path: str
    attrs: dict
    position: np.ndarray
    n_outriggers: np.ndarray
    mode: np.ndarray
    complete: np.ndarray
    time: np.ndarray
    time_units: str
    coefficients: dict
    results: dict
    n_valid: np.ndarray
    diverged: np.ndarray
    sample_observables: tuple = field(default_factory=tuple)

    @property
    def n_points(self) -> int:
        """P, the number of design points."""
        return int(self.n_outriggers.shape[0])

    @property
    def schema_version(self) -> int:
        """The file's schema version (already checked to be supported)."""
        return int(self.attrs["schema_version"])

    def positions_of(self, point: int) -> tuple:
        """The outrigger positions x_i/L of one point, without the NaN padding."""
        n = int(self.n_outriggers[point])
        return tuple(float(x) for x in self.position[point, :n])

    def observable(self, name: str) -> Observable:
        """One observable, with an error naming the available ones if absent."""
        if name not in self.results:
            available = ", ".join(sorted(self.results)) or "none"
            raise PagodaFileError(
                f"{self.path}: no observable '{name}' in /results (available: {available})"
            )
        return self.results[name]


def load(path: str | os.PathLike) -> PagodaResults:
    """Read a pagoda result file; raise PagodaFileError for anything unusable."""
    path = os.fspath(path)
    if not os.path.exists(path):
        raise PagodaFileError(f"{path}: no such file")
    try:
        h5 = h5py.File(path, "r")
    except OSError as exc:
        raise PagodaFileError(f"{path}: not a readable HDF5 file ({exc})") from None
    with h5:
        attrs = _read_attrs(h5)
        _check_schema_version(path, attrs)
        return _read_contents(path, h5, attrs)


def _read_contents(path: str, h5: h5py.File, attrs: dict) -> PagodaResults:
    """Read the groups once the schema version is known to be readable."""
    design = {
        name: _dataset(path, h5, f"/design/{name}")
        for name in ("position", "n_outriggers", "mode", "complete")
    }
    time = _dataset(path, h5, "/time")
    results = {
        name: _read_observable(path, h5, name)
        for name in _observable_names(path, h5)
    }
    loaded = PagodaResults(
        path=path,
        attrs=attrs,
        position=np.atleast_2d(design["position"].astype(float)),
        n_outriggers=design["n_outriggers"].astype(int),
        mode=design["mode"].astype(int),
        complete=design["complete"].astype(bool),
        time=time.astype(float),
        time_units=_decode(h5["/time"].attrs.get("units", "")),
        coefficients=_read_group(h5, "/coefficients"),
        results=results,
        n_valid=_dataset(path, h5, "/results/n_valid").astype(int),
        diverged=_dataset(path, h5, "/results/diverged").astype(int),
        sample_observables=tuple(sorted(h5["/samples"])) if "samples" in h5 else (),
    )
    _check_shapes(loaded)
    return loaded


def _decode(value):
    """h5py returns strings as bytes or str depending on how they were written;
    the analysis wants str everywhere and plain Python numbers for scalars."""
    if isinstance(value, bytes):
        return value.decode("utf-8", errors="replace")
    if isinstance(value, np.ndarray) and value.shape in ((), (1,)):
        return _decode(value.reshape(()).item())
    if isinstance(value, np.generic):
        return value.item()
    return value


def _read_attrs(h5: h5py.File) -> dict:
    """Root attributes as a plain dict of str / int / float."""
    return {key: _decode(h5.attrs[key]) for key in h5.attrs}


def _check_schema_version(path: str, attrs: dict) -> None:
    """Refuse files whose layout this code was not written for, before reading
    anything else, so a schema change cannot produce silently wrong figures."""
    if "schema_version" not in attrs:
        raise PagodaFileError(f"{path}: no schema_version attribute; not a pagoda result file?")
    version = attrs["schema_version"]
    if isinstance(version, (bool, str)) or not float(version).is_integer():
        raise PagodaFileError(f"{path}: schema_version {version!r} is not an integer")
    if int(version) not in SUPPORTED_SCHEMA_VERSIONS:
        supported = ", ".join(str(v) for v in SUPPORTED_SCHEMA_VERSIONS)
        raise PagodaFileError(
            f"{path}: unknown schema_version {int(version)} (this analysis reads {supported})"
        )


def _dataset(path: str, h5: h5py.File, name: str) -> np.ndarray:
    """A required dataset as an array, with an error naming it if absent."""
    obj = h5.get(name)
    if not isinstance(obj, h5py.Dataset):
        raise PagodaFileError(f"{path}: missing dataset {name}")
    return np.asarray(obj[()])


def _observable_names(path: str, h5: h5py.File) -> list:
    """The /results subgroups; /results/n_valid and /results/diverged are
    datasets beside them, not observables."""
    group = h5.get("/results")
    if not isinstance(group, h5py.Group):
        raise PagodaFileError(f"{path}: missing group /results")
    return [name for name, obj in group.items() if isinstance(obj, h5py.Group)]


def _read_observable(path: str, h5: h5py.File, name: str) -> Observable:
    """One /results/<obs> group; optional per-realization arrays become None."""
    group = h5[f"/results/{name}"]
    required = {key: _dataset(path, h5, f"/results/{name}/{key}").astype(float)
                for key in _REQUIRED_OBS_DATASETS}
    optional = {key: np.asarray(group[key][()], dtype=float) if key in group else None
                for key in _OPTIONAL_OBS_DATASETS}
    return Observable(
        name=name,
        units=str(_decode(group.attrs.get("units", ""))),
        description=str(_decode(group.attrs.get("description", ""))),
        **required,
        **optional,
    )


def _read_group(h5: h5py.File, name: str) -> dict:
    """All datasets of a group as a dict. /coefficients differs between the
    single-mode and coupled forms, so it is read as-is rather than checked."""
    group = h5.get(name)
    if not isinstance(group, h5py.Group):
        return {}
    return {key: np.asarray(obj[()]) for key, obj in group.items()
            if isinstance(obj, h5py.Dataset)}


def _check_shapes(res: PagodaResults) -> None:
    """Catch a writer that disagrees with the schema on array shapes here,
    with a message naming the dataset, instead of as an IndexError in a plot."""
    if res.n_outriggers.ndim != 1 or res.time.ndim != 1:
        raise PagodaFileError(f"{res.path}: /design/n_outriggers and /time must be 1-D")
    n_points, n_times = res.n_points, res.time.shape[0]
    expected = {
        "/design/position": (res.position.shape[0],),
        "/design/mode": res.mode.shape,
        "/design/complete": res.complete.shape,
        "/results/n_valid": res.n_valid.shape,
        "/results/diverged": res.diverged.shape,
    }
    for obs in res.results.values():
        for key in _REQUIRED_OBS_DATASETS:
            expected[f"/results/{obs.name}/{key}"] = getattr(obs, key).shape
    for name, shape in expected.items():
        if shape[:1] != (n_points,):
            raise PagodaFileError(
                f"{res.path}: {name} has shape {shape} but /design/n_outriggers "
                f"has {n_points} points"
            )
    for obs in res.results.values():
        for key in ("rms", "mean"):
            shape = getattr(obs, key).shape
            if len(shape) != 2 or shape[1] != n_times:
                raise PagodaFileError(
                    f"{res.path}: /results/{obs.name}/{key} has shape {shape}, "
                    f"expected ({n_points}, {n_times})"
                )
    if np.any(res.n_outriggers > res.position.shape[1]) or np.any(res.n_outriggers < 0):
        raise PagodaFileError(
            f"{res.path}: /design/n_outriggers exceeds the columns of /design/position"
        )
