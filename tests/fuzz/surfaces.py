"""Mutants of everything around the fonts: designspaces, build reports, batch manifests, caches and model folders.

Each surface starts from a real, working example made once per run (:func:`seeds`): the sample
designspace, the report and cache a one-step tiny-model build of Quicksand wrote, a two-font manifest
and the tiny random Stable Diffusion folder. A mutation damages one thing the way a hand edit, a broken
exporter, a full disk or an attacker with write access to a shared folder would: numbers that are not
numbers, fields of the wrong kind, JSON and TOML nested 100,000 deep, files replaced by links to
``/dev/zero``, FIFOs or folders, links out of a cache, entries whose contours were swapped. Every
mutation returns what it did, in words, and the commands a user would run on the result
(:class:`SurfaceMutant`); :mod:`tests.fuzz.harness` runs and judges them.

A canary folder beside each mutant holds a file nothing may delete or change, whatever links point at
it: a cache prune that follows a link into it is caught as ``outside_touched``.
"""

from __future__ import annotations

import json
import os
import random
import re
import shutil
import subprocess
import sys
from collections.abc import Callable
from dataclasses import dataclass
from functools import cache
from pathlib import Path

SAMPLES = Path(__file__).resolve().parents[2] / "sample_fonts"
QUICKSAND = SAMPLES / "Quicksand-Regular.ttf"
DESIGNSPACE = SAMPLES / "InterSample.designspace"
DESIGNSPACE_UFOS = ("InterSample-Regular.ufo", "InterSample-Black.ufo")
DEEP = 100_000
"""Nesting depth of the deep JSON/TOML/XML mutants (Python's recursion limit is 1,000)."""
ODD_VALUES: tuple[object, ...] = (None, True, -1, 0, 10**15, 1e308, -1e308, "", "x" * 10_000, "nan", "inf",
                                  [], [[]], {}, {"a": 1}, [1, "B"], int("9" * 4000), 3.5, ["B", None])
"""What a wrong field may hold: each kind a JSON field can take, out of range or absurd."""


@dataclass(frozen=True)
class SurfaceMutant:
    """One damaged surface: the commands to run on it and the paths nothing may touch."""

    seed: int
    index: int
    family: str
    description: str
    commands: tuple[tuple[str, ...], ...]
    """``wai-font`` argument lists, run in order."""
    guarded: tuple[Path, ...]
    """Inputs that must be byte-identical afterwards (the canary folder included)."""
    canary: Path


@dataclass(frozen=True)
class Seeds:
    """The working examples every mutant starts from."""

    model: Path
    report: Path
    cache: Path
    font: Path
    outline: Path


@cache
def seeds(workdir: Path) -> Seeds:
    """Make the tiny model, one report and one cache under ``workdir/seeds`` (once per process and folder)."""
    from tests.cli import write_outline_svg
    from wai_font.testing.tiny_model import save_tiny_sd

    folder = workdir / "seeds"
    shutil.rmtree(folder, ignore_errors=True)
    folder.mkdir(parents=True)
    (folder / "tiny-model").mkdir()
    model = save_tiny_sd(folder / "tiny-model")
    outline = write_outline_svg(QUICKSAND, "B", folder / "B.svg")
    output = folder / "QuicksandBear-Regular.ttf"
    # A separate process: the build's torch settings and logging stay out of the fuzzing process.
    done = subprocess.run([sys.executable, "-m", "wai_font", "build", str(QUICKSAND), "--concept", "bear", "--glyphs",
                           "B", "--steps", "1", "--model", str(model), "-o", str(output), "--cache",
                           str(folder / "cache"), "-q"], capture_output=True, text=True,
                          env={**os.environ, "HF_HUB_OFFLINE": "1"}, timeout=600)
    if done.returncode != 0:
        raise RuntimeError(f"the seed build failed: {done.stderr.strip()[-500:]}")
    return Seeds(model=model, report=output.with_name(output.stem + ".report.json"), cache=folder / "cache",
                 font=QUICKSAND, outline=outline)


def _deep_json(depth: int = DEEP) -> str:
    return "[" * depth + "]" * depth


def _special_file(rng: random.Random, path: Path, canary: Path) -> str:
    """Replace ``path`` with something that is not a plain file of its own."""
    if path.is_dir() and not path.is_symlink():
        shutil.rmtree(path)
    else:
        path.unlink(missing_ok=True)
    kind = rng.choice(["devzero", "fifo", "folder", "dangling", "canary", "huge"])
    match kind:
        case "devzero":
            path.symlink_to("/dev/zero")
        case "fifo":
            os.mkfifo(path)
        case "folder":
            path.mkdir()
        case "dangling":
            path.symlink_to(path.parent / "nothing-here")
        case "canary":
            path.symlink_to(canary / "keep.txt")
        case "huge":
            with open(path, "wb") as stream:
                stream.truncate(200 << 20)  # sparse: 200 MiB of zeros that take no disk
    return f"{path.name} is {kind}"


def _json_field(rng: random.Random, data: dict, label: str) -> str:
    """Set, drop or add one field of a JSON object (or of the object under one of its keys)."""
    target, where = data, label
    nested = [k for k, v in data.items() if isinstance(v, dict)]
    if nested and rng.random() < 0.6:
        key = rng.choice(nested)
        target, where = data[key], f"{label}.{key}"
    action = rng.choice(["set", "set", "set", "drop", "add"])
    if action == "add" or not target:
        target[f"unknown_{rng.randrange(100)}"] = rng.choice(ODD_VALUES)
        return f"{where}: an unknown field"
    key = rng.choice(sorted(target))
    if action == "drop":
        del target[key]
        return f"{where}.{key} dropped"
    value = rng.choice(ODD_VALUES)
    target[key] = value
    return f"{where}.{key} = {json.dumps(value)[:40]}"


# designspace


NUMBERS = ("nan", "inf", "-inf", "1e309", "-0", "", "abc", "9" * 400, "-1e300", "0x10")


def designspace_mutant(rng: random.Random, folder: Path, canary: Path) -> tuple[Path, str]:
    """The sample designspace and its masters in ``folder``, with one thing in the document broken."""
    for name in DESIGNSPACE_UFOS:
        shutil.copytree(SAMPLES / name, folder / name)
    path = folder / DESIGNSPACE.name
    text = DESIGNSPACE.read_text()
    kind = rng.choice(["number", "number", "drop", "duplicate", "filename", "format", "deep", "rule", "map",
                       "bytes", "dimension", "master_file"])
    match kind:
        case "number":
            spots = list(re.finditer(r'(minimum|maximum|default|xvalue|uservalue)="[^"]*"', text))
            spot = rng.choice(spots)
            value = rng.choice(NUMBERS)
            text = text[: spot.start()] + f'{spot.group(1)}="{value}"' + text[spot.end():]
            description = f"{spot.group(1)}={value[:20]!r}"
        case "drop":
            tag = rng.choice(["axes", "axis", "sources", "source", "location", "dimension", "labels"])
            text, count = re.subn(rf"<{tag}\b[^>]*?(/>|>.*?</{tag}>)", "", text, count=1, flags=re.S)
            description = f"<{tag}> dropped" if count else "nothing dropped"
        case "duplicate":
            source = re.search(r"<source\b.*?</source>", text, flags=re.S).group(0)
            text = text.replace("</sources>", source.replace('name="master.', 'name="copy.') + "</sources>")
            description = "a source twice"
        case "filename":
            value = rng.choice(["x" * 5000 + ".ufo", "/etc/passwd.ufo", "../../outside.ufo", "", "Missing.ufo",
                                "InterSample-Regular.ufo/glyphs", "a\x01b.ufo"])
            text = text.replace('filename="InterSample-Black.ufo"', f'filename="{value}"', 1)
            description = f"the Black source's filename is {value[:30]!r}"
        case "format":
            value = rng.choice(["99.0", "abc", "", "4.1", "-1", "5.999"])
            text = text.replace('format="5.0"', f'format="{value}"')
            description = f"format {value!r}"
        case "deep":
            text = text.replace("<axes>", "<axes>" + "<x>" * DEEP + "</x>" * DEEP)
            description = f"{DEEP} nested elements"
        case "rule":
            a, b = rng.choice(["A", "B", "Z.nothere", "", "B"]), rng.choice(["B", "A", "nothere", "A", ""])
            axis = rng.choice(["Weight", "Weight", "Slant", ""])
            low, high = rng.choice(NUMBERS[:6] + ("600",)), rng.choice(("900", "nan", "300"))
            text = text.replace("</sources>", f'</sources><rules><rule name="r"><conditionset><condition name="{axis}" '
                                              f'minimum="{low}" maximum="{high}"/></conditionset><sub name="{a}" '
                                              f'with="{b}"/></rule></rules>')
            description = f"rule {a!r}->{b!r} on {axis!r} {low!r}..{high!r}"
        case "map":
            pairs = [(rng.choice(("400", "700", "900", "nan", "2000")), rng.choice(("400", "300", "nan", "inf", "900")))
                     for _ in range(rng.randint(1, 4))]
            text = text.replace("<labels>", "".join(f'<map input="{i}" output="{o}"/>' for i, o in pairs) + "<labels>")
            description = f"map {pairs}"
        case "bytes":
            data = bytearray(text.encode())
            for _ in range(rng.randint(1, 8)):
                data[rng.randrange(len(data))] = rng.randrange(256)
            path.write_bytes(bytes(data))
            return path, "bytes flipped"
        case "dimension":
            text = text.replace('<dimension name="Weight" xvalue="900"/>',
                                f'<dimension name="{rng.choice(["Width", "", "wght"])}" xvalue="900"/>', 1)
            description = "a dimension on another axis"
        case "master_file":
            description = "the Black master: " + _special_file(rng, folder / "InterSample-Black.ufo", canary)
    path.write_text(text)
    return path, description


# build report


def report_mutant(rng: random.Random, folder: Path, canary: Path, seed: Seeds) -> tuple[Path, str]:
    """The seed build's report in ``folder`` with one field wrong, the file damaged or not a plain file."""
    path = folder / "Again.report.json"
    data = json.loads(seed.report.read_text())
    kind = rng.choice(["field", "field", "field", "deep", "bytes", "special", "digits", "paths"])
    match kind:
        case "field":
            description = _json_field(rng, data, "report")
        case "deep":
            data["config"][rng.choice(sorted(data["config"]))] = "@DEEP@"
            path.write_text(json.dumps(data).replace('"@DEEP@"', _deep_json()))
            return path, "a field nested 100,000 deep"
        case "bytes":
            text = bytearray(json.dumps(data).encode())
            for _ in range(rng.randint(1, 4)):
                text[rng.randrange(len(text))] = rng.randrange(256)
            path.write_bytes(bytes(text))
            return path, "bytes flipped"
        case "special":
            path.write_text("{}")
            return path, _special_file(rng, path, canary)
        case "digits":
            data["config"]["seed"] = "@DIGITS@"
            path.write_text(json.dumps(data).replace('"@DIGITS@"', "7" * 100_000))
            return path, "a seed of 100,000 digits"
        case "paths":
            field = rng.choice(["output", "preview_dir", "cache", "font", "model"])
            data["config"][field] = rng.choice([str(canary / "keep.txt"), str(canary), "/dev/zero", "/", "~root/x"])
            description = f"report.config.{field} points at {data['config'][field]}"
    path.write_text(json.dumps(data))
    return path, description


# batch manifest


def manifest_text(model: Path) -> str:
    return (f'[defaults]\nsteps = 1\nmodel = "{model}"\n\n[[fonts]]\npath = "{QUICKSAND}"\n[fonts.concepts]\n'
            f'bear = "B,e"\n\n[[fonts]]\npath = "{SAMPLES}/Cantarell-*.otf"\nseed = 2\n[fonts.concepts]\n'
            'cat = ["c"]\n')


TOML_VALUES = ('-1', '0', '1e400', 'nan', 'inf', '"B,,,"', '""', '[]', '[[]]', '{}', 'true', '"*"',
               '"../../*"', '"/dev/zero"', '99999999999999999999', '"' + "x" * 5000 + '"', '{a = 1}')


def manifest_mutant(rng: random.Random, folder: Path, canary: Path, seed: Seeds) -> tuple[Path, str]:
    """A two-font manifest in ``folder`` with one value, key or line wrong, or the file not a plain file."""
    path = folder / "jobs.toml"
    lines = manifest_text(seed.model).splitlines()
    kind = rng.choice(["value", "value", "value", "key", "deep", "line", "special", "concepts"])
    match kind:
        case "value":
            spots = [i for i, line in enumerate(lines) if " = " in line]
            index = rng.choice(spots)
            key, value = lines[index].split(" = ", 1)[0], rng.choice(TOML_VALUES)
            lines[index] = f"{key} = {value}"
            description = f"{key} = {value[:30]}"
        case "key":
            key = rng.choice(["stepz", "output", "lr", "seed", "views", "precision", "device", "location",
                              "preview_dir", "cache", "allow_pickle", "word", "face", "guidance_scale"])
            value = rng.choice(TOML_VALUES)
            lines.insert(rng.choice([2, 6]), f"{key} = {value}")
            description = f"{key} = {value[:30]}"
        case "deep":
            lines.insert(2, "x = " + "[" * DEEP + "]" * DEEP)
            description = f"a value nested {DEEP} deep"
        case "line":
            index = rng.randrange(len(lines))
            lines[index] = rng.choice(["[[fonts]]", "[fonts.concepts]", "[defaults]", "= 3", "path = ", "\x00"])
            description = f"line {index + 1} replaced"
        case "special":
            path.write_text("")
            return path, _special_file(rng, path, canary)
        case "concepts":
            count = rng.choice([0, 21, 40])
            lines += ["", "[[fonts]]", f'path = "{QUICKSAND}"', "[fonts.concepts]"]
            lines += [f'c{i} = "B"' for i in range(count)]
            description = f"a font with {count} concepts"
    path.write_text("\n".join(lines) + "\n", errors="surrogateescape")
    return path, description


# glyph cache


def cache_mutant(rng: random.Random, folder: Path, canary: Path, seed: Seeds) -> tuple[Path, str]:
    """A copy of the seed cache in ``folder`` with an entry, a shard or the checkpoints folder damaged."""
    path = folder / "cache"
    shutil.copytree(seed.cache, path, symlinks=True)
    entries = sorted(path.glob("entries/*/*.json"))
    entry = rng.choice(entries)
    kind = rng.choice(["contours", "field", "deep", "special", "shard_link", "checkpoints", "checkpoint_items",
                       "bytes"])
    match kind:
        case "contours":
            data = json.loads(entry.read_text())
            value = data.get("value", data)
            if isinstance(value, dict) and "contours" in value:
                value["contours"] = [[[0, 0], [0, 700], [500, 700], [500, 0]]]
            entry.write_text(json.dumps(data))
            description = "an entry's contours replaced with a square"
        case "field":
            data = json.loads(entry.read_text())
            description = _json_field(rng, data, "entry")
            entry.write_text(json.dumps(data))
        case "deep":
            entry.write_text(_deep_json())
            description = f"an entry nested {DEEP} deep"
        case "special":
            description = "an entry: " + _special_file(rng, entry, canary)
        case "shard_link":
            shard = entry.parent
            shutil.copytree(shard, canary / "shard-copy")
            shutil.rmtree(shard)
            shard.symlink_to(canary / "shard-copy", target_is_directory=True)
            description = "an entries shard is a link to a folder outside the cache"
        case "checkpoints":
            checkpoints = path / "checkpoints"
            shutil.rmtree(checkpoints, ignore_errors=True)
            checkpoints.symlink_to(canary, target_is_directory=True)
            description = "checkpoints is a link to a folder outside the cache"
        case "checkpoint_items":
            checkpoints = path / "checkpoints"
            checkpoints.mkdir(exist_ok=True)
            (checkpoints / "sub.safetensors").mkdir()
            (checkpoints / "dangling.safetensors").symlink_to(path / "nothing")
            (checkpoints / "outside.safetensors").symlink_to(canary / "keep.txt")
            description = "checkpoints holds a folder, a dangling link and a link out"
        case "bytes":
            data = bytearray(entry.read_bytes())
            for _ in range(rng.randint(1, 6)):
                data[rng.randrange(len(data))] = rng.randrange(256)
            entry.write_bytes(bytes(data))
            description = "bytes of an entry flipped"
    return path, description


# model folder

MODEL_FILES = ("model_index.json", "unet/config.json", "vae/config.json", "text_encoder/config.json",
               "scheduler/scheduler_config.json", "tokenizer/tokenizer_config.json", "tokenizer/tokenizer.json")
WEIGHTS = ("unet/diffusion_pytorch_model.safetensors", "vae/diffusion_pytorch_model.safetensors",
           "text_encoder/model.safetensors")


def model_mutant(rng: random.Random, folder: Path, canary: Path, seed: Seeds) -> tuple[Path, str]:
    """A copy of the tiny model in ``folder`` with a config, a tokenizer file or a weights file damaged."""
    path = folder / "model"
    shutil.copytree(seed.model, path)
    kind = rng.choice(["config", "config", "deep", "special", "weights", "swap", "pickle_index", "drop"])
    match kind:
        case "config":
            name = rng.choice(MODEL_FILES)
            data = json.loads((path / name).read_text())
            description = f"{name}: " + (_json_field(rng, data, name) if isinstance(data, dict) else "not an object")
            (path / name).write_text(json.dumps(data))
        case "deep":
            name = rng.choice(MODEL_FILES)
            (path / name).write_text(_deep_json())
            description = f"{name} nested {DEEP} deep"
        case "special":
            name = rng.choice(MODEL_FILES + WEIGHTS)
            description = f"{name}: " + _special_file(rng, path / name, canary)
        case "weights":
            name = rng.choice(WEIGHTS)
            data = bytearray((path / name).read_bytes())
            cut = rng.choice(["truncate", "flip", "header"])
            if cut == "truncate":
                data = data[: rng.randrange(len(data))]
            elif cut == "flip":
                for _ in range(8):
                    data[rng.randrange(len(data))] = rng.randrange(256)
            else:
                data[:8] = (10**12).to_bytes(8, "little")
            (path / name).write_bytes(bytes(data))
            description = f"{name}: {cut}"
        case "swap":
            a, b = rng.sample(WEIGHTS, 2)
            shutil.copy(seed.model / a, path / b)
            description = f"{b} holds {a}'s weights"
        case "pickle_index":
            index = {"metadata": {}, "weight_map": {"conv_in.weight": rng.choice(
                ["diffusion_pytorch_model-00001.bin", "../../outside.safetensors", "/etc/passwd", "missing.safetensors"])}}
            (path / "unet" / "diffusion_pytorch_model.safetensors").unlink()
            (path / "unet" / "diffusion_pytorch_model.safetensors.index.json").write_text(json.dumps(index))
            (path / "unet" / "diffusion_pytorch_model-00001.bin").write_bytes(b"\x80\x04not a real pickle")
            description = f"unet weights index naming {index['weight_map']['conv_in.weight']}"
        case "drop":
            name = rng.choice(MODEL_FILES + WEIGHTS)
            (path / name).unlink()
            description = f"{name} missing"
    return path, description


SURFACES: dict[str, Callable[..., tuple[Path, str]]] = {
    "designspace": designspace_mutant, "report": report_mutant, "manifest": manifest_mutant,
    "cache": cache_mutant, "model": model_mutant,
}
