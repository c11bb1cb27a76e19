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

A report says what was optimised, nothing else: how the run went (``resume``, ``force``), where it wrote
(``output``, ``preview_dir``), the cache it used and its pickle permission are never taken from it
(:data:`NOT_A_RECIPE`); they come from the command line or its defaults.

The font and a local model folder are stored as absolute paths, so a report builds again from any
working directory; a relative one (a report of an older version, or one moved with its font) is taken
relative to the report's folder, or, when nothing is there, the working directory.
:data:`FROM_REPORT` names the fields a message can then say came from the report. This module imports torch (through the loop's config); it sits beside the job it describes (:mod:`wai_font.pipeline.job`).
"""

from __future__ import annotations

import json
from collections.abc import Mapping
from dataclasses import fields
from pathlib import Path

from wai_font.errors import ConfigError, WaiFontError
from wai_font.files import read_plain_file
from wai_font.model_source import looks_like_path
from wai_font.pipeline.job import BuildConfig

_PATHS = ("font", "output", "preview_dir", "cache", "include_root")
NOT_A_RECIPE = ("resume", "force", "output", "preview_dir", "cache", "allow_pickle", "include_root")
"""Not taken from a report: how the first run went (a rebuild starts afresh and refuses to overwrite),
and where it wrote, which cache it trusted, whether it ran pickles and which files it let includes read. A report received from someone
else decides what is optimised, never where files go or what code runs."""
FROM_REPORT = ("font", "model")
"""The report's paths a rebuild reads (the font, a local model folder), resolved by :func:`report_path`."""
MAX_REPORT_BYTES = 64 << 20
"""A report holds settings and a few thousand diagnostics; a larger file is not one."""
_KINDS: dict[str, tuple[type, ...]] = {
    "font": (str,), "concept": (str,), "model": (str,), "negative_prompt": (str,), "device": (str,),
    "precision": (str,), "vary": (str,), "prompt": (str, type(None)), "family_name": (str, type(None)),
    "word": (str, type(None)), "keep_family": (bool,), "morph_axis": (bool,), "face": (int, type(None)),
}
"""What each BuildConfig field of a report must be in JSON (numbers are checked by the configs)."""


def read_report(path: Path) -> dict:
    """The JSON of the report at ``path``; one line when it is missing, not a plain file, too big or not JSON."""
    path = Path(path)
    try:
        data = json.loads(read_plain_file(path, MAX_REPORT_BYTES, follow_link=True).decode("utf-8"))
    except FileNotFoundError:
        raise ConfigError(f"--config {path}: no such file; give the .report.json a build wrote",
                          path=path, option="config") from None
    except (OSError, UnicodeDecodeError, ValueError, RecursionError) as error:
        why = "nested too deeply" if isinstance(error, RecursionError) else type(error).__name__
        if isinstance(error, ValueError) and not isinstance(error, (json.JSONDecodeError, UnicodeDecodeError)):
            why = str(error)
        raise ConfigError(f"--config {path}: not a JSON build report ({why}); give the .report.json a build wrote",
                          path=path, option="config") from None
    if not isinstance(data, dict):
        raise ConfigError(f"--config {path}: not a build report (a JSON object with a config section)",
                          path=path, option="config")
    return data


def report_path(value: str, report: Path) -> Path:
    """A path the report holds, as the rebuild reads it: absolute as stored; a relative one from the
    report's folder, or from the working directory when only there it names something."""
    path = Path(value).expanduser()
    if path.is_absolute():
        return path
    beside = Path(report).parent / path
    return path if not beside.exists() and path.exists() else beside


def with_tone_fractions(loop: Mapping[str, object]) -> dict[str, object]:
    """A report's loop settings with an older version's tone bump in steps (``tone_center`` 300,
    ``tone_width`` 30) as the shares of the run this version takes, so the rebuild has the same weights."""
    settings = dict(loop)
    steps = settings.get("steps", 500)
    for old, new in (("tone_center", "tone_center_fraction"), ("tone_width", "tone_width_fraction")):
        value = settings.get(old)
        if (old in settings and new not in settings and isinstance(value, (int, float)) and not isinstance(value, bool)
                and isinstance(steps, int) and not isinstance(steps, bool) and steps > 0):
            settings[new] = settings.pop(old) / steps
    return settings


def build_config_from_report(data: Mapping[str, object], source: str | Path = "the report") -> BuildConfig:
    """The :class:`BuildConfig` (loop and SDS settings included) of a build report's ``config``.

    ``source``: the report's path (relative paths in it are resolved from its folder, :func:`report_path`).
    """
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
    config = {name: value for name, value in section.items() if name not in NOT_A_RECIPE}
    for name, kinds in _KINDS.items():
        if name in config and (not isinstance(config[name], kinds) or (bool not in kinds and
                                                                       isinstance(config[name], bool))):
            wanted = " or ".join("null" if kind is type(None) else kind.__name__ for kind in kinds)
            raise fail(name, f"expected {wanted}, got {json.dumps(config[name])[:40]}")
    glyphs = config.get("glyphs")
    if not isinstance(glyphs, list) or not all(isinstance(glyph, str) for glyph in glyphs):
        raise fail("glyphs", "expected a list of characters or glyph names, e.g. [\"B\"]")
    location = config.get("location", [])
    if not isinstance(location, list) or not all(
            isinstance(pair, list) and len(pair) == 2 and isinstance(pair[0], str)
            and isinstance(pair[1], (int, float)) and not isinstance(pair[1], bool) for pair in location):
        raise fail("location", "expected a list of [axis tag, number] pairs, e.g. [[\"wght\", 700]]")
    for name in _PATHS:
        if config.get(name) is not None:
            config[name] = Path(str(config[name]))
    if isinstance(config.get("font"), Path):
        config["font"] = report_path(str(config["font"]), Path(source))
    model = config.get("model")
    if isinstance(model, str) and not Path(model).is_absolute() and (
            looks_like_path(model) or (Path(source).parent / model).exists()):
        config["model"] = str(report_path(model, Path(source)))
    config["glyphs"] = tuple(glyphs)
    if "location" in config:
        config["location"] = tuple(tuple(pair) for pair in location)
    nested: dict[str, object] = {}
    if loop is not None:
        if not isinstance(loop, dict):
            raise fail("optimize", "expected an object of OptimizeConfig fields")
        parts: dict[str, object] = {}
        if "augment" in loop:
            parts["augment"] = built(AugmentConfig, loop["augment"], "optimize.augment")
        loop = with_tone_fractions(loop)
        if isinstance(loop.get("adam_betas"), list):
            parts["adam_betas"] = tuple(loop["adam_betas"])
        nested["optimize"] = built(OptimizeConfig, loop, "optimize", parts)
    if sds is not None:
        nested["sds"] = built(SDSConfig, sds, "sds")
    result = built(BuildConfig, config, "", nested)
    return result
