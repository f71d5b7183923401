"""Hydra configuration: schemas, composition and friendly one-line errors.

The parameter dataclasses of :mod:`models` (frozen, range-checked) are the schemas of the config
groups. Hydra/OmegaConf cannot compose onto frozen dataclasses, so each schema is mirrored by an
automatically generated mutable twin with the same fields; after composition the twin is turned
back into the frozen class, which runs every range check. A bad YAML or override therefore fails
here, before any work starts, with one line naming the key, the value, the unit and the range.

Config groups live in ``conf/`` (shipped inside the wheel as ``sweep/conf``)::

    conf/config.yaml        root: defaults list and top-level keys
    conf/structure/*.yaml   StructureParams
    conf/wave/*.yaml        WaveSpec
    vehicle                 VehicleParams: the sets A, B, C of models.parameter_sets (+ user YAMLs)
    contact                 WheelRailParams: the set 'default' (+ user YAMLs in conf/contact)
    conf/track/*.yaml       TrackParams
    ...                     sweep groups (study, preset, cluster) registered by sweep modules
"""

from __future__ import annotations

import dataclasses
import functools
import hashlib
import importlib
import importlib.resources
import typing
from dataclasses import field
from pathlib import Path
from typing import Any

from models.params import ParameterError, Validated, check_value, quantity, range_text
from models.simulate import DT_MAX, SPEED_MAX
from models.units import M_S_TO_KMH


class ConfigError(ValueError):
    """A configuration problem; the message is one line."""


# group -> (schema "module:Class", default option). Sweep modules add their groups here.
GROUPS: dict[str, tuple[str, str]] = {
    "structure": ("models.structure:StructureParams", "default"),
    "wave": ("sweep.waves:WaveSpec", "sine"),
    "vehicle": ("models.vehicle:VehicleParams", "A"),
    "contact": ("models.wheel_rail:WheelRailParams", "default"),
    "track": ("models.track:TrackParams", "straight"),
    "cluster": ("sweep.backends:ClusterSpec", "local"),
    "study": ("sweep.studies.grid:StudySpec", "all"),
    "preset": ("sweep.studies.grid:PresetSpec", "quick"),
}


@dataclasses.dataclass(frozen=True)
class SolverSpec(Validated):
    """Integrator settings (the ``solver`` group).

    Attributes
    ----------
    dt : float or None
        Vehicle integrator step [s]; None = the model's default
        (:data:`models.simulate.DT_DEFAULT`).
    t_end : float or None
        Simulated duration [s]; None = the length of the input.
    """

    _prefix = "solver."

    dt: float | None = quantity(None, "s", 0.0, DT_MAX, lo_open=True,
                                doc="vehicle integrator step", source="numerical choice")
    t_end: float | None = quantity(None, "s", 0.0, 1e5, lo_open=True,
                                   doc="simulated duration", source="numerical choice")


# ranges of the numeric top-level scalars (checked at compose time, like the groups' fields)
SCALAR_RANGES: dict[str, dict] = {
    "speed_kmh": {"unit": "km/h", "lo": 0.0, "hi": SPEED_MAX * M_S_TO_KMH, "lo_open": True},
}
SEARCH_OPTIONS: tuple[str, ...] = ("grid", "adaptive")

# top-level scalar keys: name -> (type, default, help)
SCALARS: dict[str, tuple[Any, Any, str]] = {
    "speed_kmh": (float, 260.0, "train speed [km/h]"),
    "out": (typing.Optional[str], None, "output folder; default results/<preset>"),
    "rigid_track": (bool, False, "no structure under the track (differential-displacement runs)"),
    "search": (str, "grid", "sweep search: grid (every ladder step) or adaptive (walk each limit line)"),
    "overwrite": (bool, False, "replace existing result stores instead of resuming them"),
    "allow_model_change": (bool, False, "resume a store written by another models version "
                           "(each case records its version)"),
    "force_unlock": (bool, False, "take over a store's driver lock held on another host"),
    "repair": (bool, False, "railsweep verify: reset damaged blocks so the next run redoes them"),
    "analyze": (bool, True, "railsweep run: analyse the stores when every case is done "
                "(limits, fits, figures, report)"),
}


def conf_dir() -> Path:
    """The config tree: the installed copy (``sweep/conf``) or the repository's ``conf/``."""
    packaged = importlib.resources.files("sweep") / "conf"
    if packaged.is_dir():
        return Path(str(packaged))
    repo = Path(__file__).resolve().parents[2] / "conf"
    if repo.is_dir():
        return repo
    raise ConfigError("config tree not found: neither sweep/conf nor the repository conf/ exists")


def _load(path: str):
    module, name = path.split(":")
    return getattr(importlib.import_module(module), name)


@functools.cache
def schemas() -> dict[str, type]:
    """Schema class per config group."""
    return {group: _load(path) for group, (path, _) in GROUPS.items()}


@functools.cache
def _twin(cls: type) -> type:
    """A mutable dataclass with the same fields as frozen ``cls`` (OmegaConf schema)."""
    fields = []
    hints = typing.get_type_hints(cls)
    for f in dataclasses.fields(cls):
        tp = hints.get(f.name, Any)
        if dataclasses.is_dataclass(tp):
            sub = _twin(tp)
            fields.append((f.name, sub, field(default_factory=sub)))
            continue
        if f.default is not dataclasses.MISSING:
            default = field(default=f.default)
        elif f.default_factory is not dataclasses.MISSING:
            default = field(default_factory=f.default_factory)
        else:
            default = field(default=None)
        if tp not in (float, int, str, bool) and typing.get_origin(tp) not in (list, dict):
            tp = Any  # unions other than Optional are not OmegaConf types; frozen class validates
        fields.append((f.name, tp, default))
    return dataclasses.make_dataclass(f"{cls.__name__}Schema", fields)


@functools.cache
def root_schema() -> type:
    """The root structured config: one field per group plus the top-level scalars."""
    fields: list = [(g, _twin(c), field(default_factory=_twin(c))) for g, c in schemas().items()]
    fields.append(("solver", _twin(SolverSpec), field(default_factory=_twin(SolverSpec))))
    for name, (tp, default, _) in SCALARS.items():
        fields.append((name, tp, field(default=default)))
    return dataclasses.make_dataclass("RailsweepSchema", fields)


@dataclasses.dataclass(frozen=True)
class RailsweepConfig:
    """A composed, validated configuration.

    Attributes
    ----------
    groups : dict
        Frozen, validated parameter objects by group name (``structure``, ``wave`` ...).
    values : dict
        Top-level scalars (``speed_kmh``, ``out`` ...) and ``solver``.
    choices : dict
        The option chosen in each group (``{'vehicle': 'A', ...}``).
    yaml : str
        The resolved config as YAML (for provenance).
    """

    groups: dict
    values: dict
    choices: dict
    yaml: str

    def __getattr__(self, name: str) -> Any:
        groups = object.__getattribute__(self, "groups")
        if name in groups:
            return groups[name]
        values = object.__getattribute__(self, "values")
        if name in values:
            return values[name]
        raise AttributeError(name)

    @property
    def hash(self) -> str:
        """sha256 of the resolved YAML (first 16 hex digits)."""
        return hashlib.sha256(self.yaml.encode()).hexdigest()[:16]

    def hash_without(self, *keys: str) -> str:
        """Hash of the resolved config with top-level ``keys`` left out (e.g. cluster, out)."""
        import yaml as _yaml

        data = _yaml.safe_load(self.yaml)
        for k in keys:
            data.pop(k, None)
        text = _yaml.safe_dump(data, sort_keys=True)
        return hashlib.sha256(text.encode()).hexdigest()[:16]


def out_dir(cfg: RailsweepConfig) -> Path:
    """Output folder of a run: ``out=`` or ``results/<preset>``."""
    return Path(cfg.out) if cfg.out else Path("results") / cfg.preset.name


def _freeze(cls: type, obj: Any) -> Any:
    """Turn a composed twin instance back into the frozen, validated ``cls``."""
    if obj is None:
        return None
    hints = typing.get_type_hints(cls)
    kwargs = {}
    for f in dataclasses.fields(cls):
        value = getattr(obj, f.name)
        tp = hints.get(f.name)
        if dataclasses.is_dataclass(tp) and value is not None:
            value = _freeze(tp, value)
        elif isinstance(value, list):
            value = list(value)
        kwargs[f.name] = value
    return cls(**kwargs)


def group_options(group: str) -> list[str]:
    """Names of the options of a config group: its YAML files and its parameter sets."""
    from models.parameter_sets import SETS

    folder = conf_dir() / group
    names = {p.stem for p in folder.glob("*.yaml")} if folder.is_dir() else set()
    return sorted(names | set(SETS.get(group, {})))


def _register_parameter_sets(cs) -> None:
    """Every :mod:`models.parameter_sets` set becomes a Hydra option of its group.

    The values have one home (the parameter set, with its sources); the composed config, and so
    every store's provenance, still lists each number.
    """
    from models.parameter_sets import SETS

    for group, sets in SETS.items():
        for name, pset in sets.items():
            if (conf_dir() / group / f"{name}.yaml").exists():
                raise ConfigError(f"conf/{group}/{name}.yaml shadows the parameter set {name!r}; "
                                  "rename the file")
            twin = _twin(pset.schema)
            cs.store(group=group, name=name, node=twin(**pset.values()))


def _field_meta(group: str, key: str) -> dict:
    cls = schemas().get(group)
    if cls is None:
        return {}
    for f in dataclasses.fields(cls):
        if f.name == key:
            return dict(f.metadata)
    return {}


def _check_overrides(overrides: list[str]) -> None:
    """Reject unknown keys and unknown group options with a one-line message."""
    groups = schemas()
    for ov in overrides:
        if "=" not in ov:
            raise ConfigError(f"'{ov}' is not an override; write key=value (e.g. structure.feq=1.0)")
        key, value = ov.split("=", 1)
        key = key.lstrip("+~")
        if key in groups:
            options = group_options(key)
            if value not in options:
                raise ConfigError(f"{key}={value}: unknown option; valid options are {', '.join(options)}")
            continue
        head, _, rest = key.partition(".")
        if head in groups:
            names = [f.name for f in dataclasses.fields(groups[head])]
            if rest.split(".")[0] not in names:
                raise ConfigError(f"{key}={value}: unknown key; valid keys of {head} are {', '.join(names)}")
            continue
        if head == "solver":
            names = [f.name for f in dataclasses.fields(SolverSpec)]
            if rest not in names:
                raise ConfigError(f"{key}={value}: unknown key; valid keys of solver are {', '.join(names)}")
            continue
        if key not in SCALARS:
            valid = sorted([*groups, "solver", *SCALARS])
            raise ConfigError(f"{key}={value}: unknown key; valid top-level keys are {', '.join(valid)}")


def compose(overrides: list[str] | tuple[str, ...] = (), config_name: str = "config") -> RailsweepConfig:
    """Compose ``conf/config.yaml`` with Hydra-style ``overrides`` and validate every group.

    Raises
    ------
    ConfigError, ParameterError
        One-line messages naming the key, value, unit and valid range.
    """
    from hydra import compose as hydra_compose
    from hydra import initialize_config_dir
    from hydra.core.config_store import ConfigStore
    from hydra.core.global_hydra import GlobalHydra
    from hydra.errors import HydraException
    from omegaconf import OmegaConf
    from omegaconf.errors import OmegaConfBaseException

    overrides = list(overrides)
    _check_overrides(overrides)
    ConfigStore.instance().store(name="railsweep_schema", node=root_schema())
    _register_parameter_sets(ConfigStore.instance())
    GlobalHydra.instance().clear()
    try:
        with initialize_config_dir(config_dir=str(conf_dir()), version_base=None):
            cfg = hydra_compose(config_name, overrides=overrides, return_hydra_config=False)
            choices = _choices(overrides)
    except (HydraException, OmegaConfBaseException) as exc:
        raise ConfigError(_one_line(exc, overrides)) from None
    finally:
        GlobalHydra.instance().clear()
    try:
        obj = OmegaConf.to_object(cfg)
    except OmegaConfBaseException as exc:
        raise ConfigError(_one_line(exc, overrides)) from None
    groups = {g: _freeze(cls, getattr(obj, g)) for g, cls in schemas().items()}
    values = {name: getattr(obj, name) for name in SCALARS}
    values["solver"] = _freeze(SolverSpec, obj.solver)
    _check_scalars(values)
    yaml = OmegaConf.to_yaml(cfg, sort_keys=True)
    return RailsweepConfig(groups=groups, values=values, choices=choices, yaml=yaml)


def _check_scalars(values: dict) -> None:
    """Range-check the numeric top-level scalars and the search option (one-line errors)."""
    for name, meta in SCALAR_RANGES.items():
        check_value(name, values[name], meta)
    if values.get("search") not in SEARCH_OPTIONS:
        raise ConfigError(f"search={values.get('search')!r}: unknown search; valid values are "
                          f"{', '.join(SEARCH_OPTIONS)}")


def _choices(overrides: list[str]) -> dict[str, str]:
    out = {g: default for g, (_, default) in GROUPS.items()}
    for ov in overrides:
        key, _, value = ov.partition("=")
        if key in out:
            out[key] = value
    return out


def _one_line(exc: Exception, overrides: list[str]) -> str:
    """Reduce a Hydra/OmegaConf error to one line that names the key and value."""
    text = str(exc)
    key = getattr(exc, "full_key", None)
    cause = exc.__cause__ or exc.__context__
    if key is None and cause is not None:
        key = getattr(cause, "full_key", None)
        text = str(cause)
    first = text.strip().splitlines()[0] if text.strip() else type(exc).__name__
    if key:
        group, _, name = str(key).partition(".")
        value = next((ov.split("=", 1)[1] for ov in overrides if ov.split("=", 1)[0] == key), None)
        meta = _field_meta(group, name)
        rng = f"; valid range is {range_text(meta)}" if meta.get("unit") else ""
        shown = f"={value!r}" if value is not None else ""
        return f"{key}{shown}: {first}{rng}"
    return first


def describe_errors() -> tuple[type, ...]:
    """Exception types that mean bad input (exit code 2, one line, no traceback)."""
    from models.records import RecordError

    return (ConfigError, ParameterError, RecordError, FileNotFoundError)
