"""A build report is a recipe: its ``config`` section loads back into the :class:`BuildConfig` that made it.

``wai-font build`` writes ``<output>.report.json`` whose ``config`` is the whole
:class:`~wai_font.pipeline.job.BuildConfig`, with the loop (:class:`~wai_font.optimize.OptimizeConfig`, its
:class:`~wai_font.augment.AugmentConfig`) and the score distillation
(:class:`~wai_font.guidance.SDSConfig`) filled in, as JSON: paths as strings, tuples as lists.
:func:`build_config_from_report` turns that back into the configs, so ``wai-font build --config
report.json`` repeats the build with every setting, the ones no flag reaches included, and gives the
same bytes. Each config checks its own values when it is built; a report that is not one (not JSON, no
``config``, a field this version does not know, a value of the wrong kind) is one
:class:`~wai_font.errors.ConfigError` naming the file and the field.

A report says what was built, not how the run went: ``resume`` and ``force`` are not taken from it.
This module imports torch (through the loop's config); it sits beside the job it describes (:mod:`wai_font.pipeline.job`).
"""

from __future__ import annotations

import json
from collections.abc import Mapping
from dataclasses import fields, replace
from pathlib import Path

from wai_font.pipeline.job import BuildConfig
from wai_font.errors import ConfigError, WaiFontError

_PATHS = ("font", "output", "preview_dir", "cache")
_NOT_A_RECIPE = ("resume", "force")
"""How the first run went, not what it built: a rebuild starts afresh and refuses to overwrite."""


def read_report(path: Path) -> dict:
    """The JSON of the report at ``path``; one line when it is missing or not JSON."""
    path = Path(path)
    try:
        data = json.loads(path.read_text(encoding="utf-8"))
    except FileNotFoundError:
        raise ConfigError(f"--config {path}: no such file; give the .report.json a build wrote",
                          path=path, option="config") from None
    except (OSError, UnicodeDecodeError, json.JSONDecodeError) as error:
        raise ConfigError(f"--config {path}: not a JSON build report ({type(error).__name__}); give the "
                          ".report.json a build wrote", path=path, option="config") from None
    if not isinstance(data, dict):
        raise ConfigError(f"--config {path}: not a build report (a JSON object with a config section)",
                          path=path, option="config")
    return data


def build_config_from_report(data: Mapping[str, object], source: str | Path = "the report") -> BuildConfig:
    """The :class:`BuildConfig` (loop and SDS settings included) of a build report's ``config``."""
    from wai_font.augment import AugmentConfig
    from wai_font.guidance import SDSConfig
    from wai_font.optimize import OptimizeConfig

    section = data.get("config")
    if not isinstance(section, dict):
        hint = ("; a batch report holds one config per concept under concepts.<concept>.config"
                if isinstance(data.get("concepts"), dict) else "")
        raise ConfigError(f"{source}: has no config section; give the .report.json `wai-font build` wrote{hint}",
                          path=str(source), option="config")

    def fail(where: str, message: str) -> ConfigError:
        return ConfigError(f"{source}: config{'.' if where else ''}{where}: {message}", path=str(source),
                           option="config")

    def built(kind: type, values: object, where: str, nested: Mapping[str, object] | None = None):
        if not isinstance(values, dict):
            raise fail(where, f"expected an object of {kind.__name__} fields")
        known = {f.name for f in fields(kind)}
        unknown = sorted(set(values) - known)
        if unknown:
            raise fail(f"{where}.{unknown[0]}".lstrip("."), f"not a {kind.__name__} field of this wai-font version")
        try:
            return kind(**{**values, **(nested or {})})
        except WaiFontError as error:
            raise fail(where, str(error)) from None
        except TypeError as error:
            raise fail(where, f"a value of the wrong kind ({error})") from None

    loop = section.get("optimize")
    sds = section.get("sds")
    config = dict(section)
    for name in _PATHS:
        if config.get(name) is not None:
            config[name] = Path(str(config[name]))
    for name in ("glyphs",):
        if isinstance(config.get(name), list):
            config[name] = tuple(config[name])
    if isinstance(config.get("location"), list):
        config["location"] = tuple(tuple(pair) if isinstance(pair, list) else pair for pair in config["location"])
    nested: dict[str, object] = {}
    if loop is not None:
        if not isinstance(loop, dict):
            raise fail("optimize", "expected an object of OptimizeConfig fields")
        parts: dict[str, object] = {}
        if "augment" in loop:
            parts["augment"] = built(AugmentConfig, loop["augment"], "optimize.augment")
        if isinstance(loop.get("adam_betas"), list):
            parts["adam_betas"] = tuple(loop["adam_betas"])
        nested["optimize"] = built(OptimizeConfig, loop, "optimize", parts)
    if sds is not None:
        nested["sds"] = built(SDSConfig, sds, "sds")
    result = built(BuildConfig, config, "", nested)
    return replace(result, **{name: False for name in _NOT_A_RECIPE})
