"""Configuration: YAML files and ROORIENT_* environment variables.

Precedence, highest first: command-line flags > environment (``ROORIENT_KEY``)
> ``--config FILE`` or ``./roorient.yaml`` > the user config
(``$XDG_CONFIG_HOME/roorient/config.yaml``, default ``~/.config/...``) > what the
input file says (``# base:``) > defaults.  ``roorient.cli.settings.resolve`` applies
this for every command; the option declarations (``roorient.cli.options``) name
the key each option reads, and flag values are checked by the same coercers.

Files are read with ``yaml.safe_load`` only, after ``roorient.io.yaml_guard.check``
(no aliases, bounded nesting and size).  Values are coerced here, not by
YAML: PyYAML reads ``1e-6`` as a string, and ``"90"`` from the environment
must become a float.  Unknown keys produce a warning; a value of the wrong
type is a ``ConfigError`` naming the file, the line and the key.
"""

from __future__ import annotations

import math
import os
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from roorient.errors import ConfigError


def _float(value: Any) -> float:
    if isinstance(value, bool):
        raise ValueError("a boolean")
    if isinstance(value, (int, float)):
        f = float(value)
    elif isinstance(value, str):
        f = float(value.strip())
    else:
        raise ValueError(type(value).__name__)
    if not math.isfinite(f):
        raise ValueError("not finite")
    return f


def _positive(value: Any) -> float:
    f = _float(value)
    if f <= 0:
        raise ValueError("not positive")
    return f


#: the smallest significance level or power (and 1 minus the largest) the quantiles resolve:
#: 1 - 1e-16 is 1.0 in binary floating point
MIN_PROBABILITY = 1e-12


def _probability(value: Any) -> float:
    f = _float(value)
    if not MIN_PROBABILITY <= f <= 1 - MIN_PROBABILITY:
        raise ValueError("not between 0 and 1")
    return f


def max_length() -> float:
    """The largest length a setting may hold: the reader's limit for coordinates."""
    from roorient.io.parallax import MAX_MAGNITUDE

    return MAX_MAGNITUDE


def length(value: Any) -> float:
    """A positive length up to ``max_length()`` (a base, a height, a layout's b, k or z)."""
    f = _positive(value)
    if f > max_length():
        raise ValueError("too large")
    return f


def _str(value: Any) -> str:
    if isinstance(value, (str, int, float)) and not isinstance(value, bool):
        return str(value)
    raise ValueError(type(value).__name__)


def _bool(value: Any) -> bool:
    if isinstance(value, bool):
        return value
    if isinstance(value, str) and value.strip().lower() in ("1", "true", "yes", "on"):
        return True
    if isinstance(value, str) and value.strip().lower() in ("0", "false", "no", "off"):
        return False
    raise ValueError("not a boolean")


def _robust(value: Any) -> str | None:
    text = _str(value).strip().lower()
    if text == "none":
        return None
    if text not in ("huber", "danish", "igg3"):
        raise ValueError("not one of the choices")
    return text


def _choice(*allowed: str) -> Callable[[Any], str]:
    def check(value: Any) -> str:
        text = _str(value).strip()
        if text.lower() not in allowed:
            raise ValueError("not one of the choices")
        return text.lower()

    return check


def _centre(value: Any) -> str:
    text = _str(value).strip()
    if text.lower() in ("diagonal", "base"):
        return text.lower()
    parts = text.split(",")
    if len(parts) == 3:
        for part in parts:
            if abs(_float(part)) > max_length():
                raise ValueError("too large")
        return text
    raise ValueError("not a centre")


def _angle_unit(value: Any) -> str:
    from roorient.units import angle_unit

    return angle_unit(_str(value))  # the canonical name of a unit or an alias


def _int(value: Any) -> int:
    if isinstance(value, bool):
        raise ValueError("a boolean")
    f = _float(value)
    if f != int(f):
        raise ValueError("not a whole number")
    return int(f)


#: key -> (coercer, expected-description).  Other modules may register keys.
KEYS: dict[str, tuple[Callable[[Any], Any], str]] = {
    "base": (length, "a positive length up to 1e12"),
    "height": (length, "a positive length up to 1e12"),
    "centre": (_centre, "'diagonal', 'base' or 'X,Y,Z' with |X|, |Y|, |Z| <= 1e12"),
    "sigma0": (_positive, "a positive number"),
    "angle_unit": (_angle_unit, "rad, mrad, urad, gon, mgon, cc, deg or arcsec (or an alias: "
                   "degrees, grad, radians, ...)"),
    "format": (_choice("auto", "table", "json", "jsonl", "csv"), "auto, table, json, jsonl or csv"),
    "method": (_choice("auto", "qr", "cholesky"), "'auto', 'qr' or 'cholesky'"),
    "alpha": (_probability, "a probability between 1e-12 and 1 - 1e-12"),
    "beta": (_probability, "a probability between 1e-12 and 1 - 1e-12"),
    "alpha0": (_probability, "a probability between 1e-12 and 1 - 1e-12"),
    "chunk": (_int, "a whole number"),
    "residuals": (_bool, "true or false"),
    "effects": (_bool, "true or false"),
    "snoop": (_bool, "true or false"),
    "robust": (_robust, "huber, danish, igg3 or none"),
}


def register(key: str, coercer: Callable[[Any], Any], expected: str) -> None:
    """Let a command add a configuration key."""
    KEYS[key] = (coercer, expected)


def coerce(key: str, value: Any, where: str) -> Any:
    coercer, expected = KEYS[key]
    try:
        return coercer(value)
    except (ValueError, TypeError, OverflowError):
        from roorient.io.yaml_guard import short

        raise ConfigError(f"'{key}' is {short(value)}; expected {expected}",
                          source=where) from None


@dataclass
class Config:
    """Merged values from files and the environment, with where each came from."""

    values: dict[str, Any] = field(default_factory=dict)
    origin: dict[str, str] = field(default_factory=dict)
    warnings: list[str] = field(default_factory=list)
    files: list[str] = field(default_factory=list)  # the config files read, in order

    def get(self, key: str, default: Any = None) -> Any:
        return self.values.get(key, default)


def user_config_path() -> Path:
    base = os.environ.get("XDG_CONFIG_HOME") or os.path.join(os.path.expanduser("~"), ".config")
    return Path(base) / "roorient" / "config.yaml"


def _key_lines(text: str) -> dict[str, int]:
    lines: dict[str, int] = {}
    for number, line in enumerate(text.splitlines(), start=1):
        stripped = line.split("#", 1)[0]
        if ":" in stripped and not line.startswith((" ", "\t", "-")):
            lines.setdefault(stripped.split(":", 1)[0].strip(), number)
    return lines


def load_file(path: Path, cfg: Config) -> None:
    """Merge one YAML file into ``cfg`` (later calls override earlier ones)."""
    import yaml  # imported only when a config file exists

    from roorient.io.yaml_guard import YamlLimit, check, read_text

    label = str(path)
    try:
        text = read_text(path)
    except YamlLimit as exc:
        raise ConfigError(exc.message, source=label) from None
    except FileNotFoundError:
        raise ConfigError("no such config file", source=label) from None
    except UnicodeDecodeError:
        raise ConfigError("config file is not UTF-8 text; expected YAML", source=label) from None
    except OSError as exc:
        raise ConfigError(f"cannot read the config file: {exc.strerror}", source=label) from None
    try:
        check(yaml.parse(text, Loader=yaml.SafeLoader))
        data = yaml.safe_load(text)
    except YamlLimit as exc:
        raise ConfigError(exc.message, source=label, line=exc.line) from None
    except ValueError:  # PyYAML's int() of a number over Python's digit limit
        raise ConfigError("found a number of too many digits; expected a YAML mapping of "
                          "settings", source=label) from None
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        line = mark.line + 1 if mark is not None else None
        problem = getattr(exc, "problem", None) or "invalid YAML"
        raise ConfigError(f"{problem}; expected a YAML mapping of settings",
                          source=label, line=line) from None
    cfg.files.append(label)
    if data is None:
        return
    if not isinstance(data, dict):
        raise ConfigError(f"found a YAML {type(data).__name__}; expected a mapping such as "
                          "'base: 90.0'", source=label, line=1)
    lines = _key_lines(text)
    for key, value in data.items():
        name = str(key).replace("-", "_")
        where = f"{label}:{lines[str(key)]}" if str(key) in lines else label
        if name not in KEYS:
            from roorient.io.yaml_guard import short

            cfg.warnings.append(f"{where}: unknown config key {short(str(key))} ignored")
            continue
        cfg.values[name] = coerce(name, value, where)
        cfg.origin[name] = where


def load_config(explicit: str | None = None, *, cwd: Path | None = None) -> Config:
    """Build the config from the user file, the project file and the environment."""
    cfg = Config()
    user = user_config_path()
    if user.is_file():
        load_file(user, cfg)
    if explicit is not None:
        load_file(Path(explicit), cfg)
    else:
        local = (cwd or Path.cwd()) / "roorient.yaml"
        if local.is_file():
            load_file(local, cfg)
    for key in KEYS:
        env = f"ROORIENT_{key.upper()}"
        if env in os.environ:
            cfg.values[key] = coerce(key, os.environ[env], f"environment variable {env}")
            cfg.origin[key] = env
    return cfg
