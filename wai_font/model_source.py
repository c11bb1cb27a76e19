"""Where the Stable Diffusion weights come from, checked in a second and without importing torch.

``--model`` is either a local diffusers folder or a Hugging Face hub id. Everything that can be wrong with
it before a single weight is read is found here, so ``wai-font build`` refuses a bad model before torch
and diffusers load (seconds) and before any optimisation (an hour):

- a local folder must exist and have the diffusers layout::

      unet/config.json          unet/diffusion_pytorch_model.safetensors
      vae/config.json           vae/diffusion_pytorch_model.safetensors
      text_encoder/config.json  text_encoder/model.safetensors
      tokenizer/                scheduler/scheduler_config.json

  and every config it has must be a JSON object (a broken one is named);
- weights are read from safetensors only, by default. A ``.bin`` file is a Python pickle: loading it can
  run code the file's author chose. A network that has only a ``.bin`` is refused unless the caller allows
  pickles, and then only with a torch whose ``torch.load`` defaults to ``weights_only`` (torch 2.6 on),
  which refuses pickles that name anything but tensors;
- a hub id must be ``owner/name`` (a string that looks like a path is never sent to the hub).

Model loading itself (:mod:`wai_font.guidance.model`) downloads a hub id into the user's cache and runs
the same folder check on the downloaded snapshot. This module imports only the standard library.
"""

from __future__ import annotations

import json
import os
import re
from dataclasses import dataclass
from importlib.metadata import PackageNotFoundError, version
from pathlib import Path

from wai_font.errors import ModelError
from wai_font.files import read_plain_file

DEFAULT_MODEL = "stable-diffusion-v1-5/stable-diffusion-v1-5"
"""SD v1-5 on the hub (``runwayml/stable-diffusion-v1-5`` is gone)."""

SUBFOLDERS = ("unet", "vae", "text_encoder", "tokenizer", "scheduler")
"""The subfolders of a diffusers Stable Diffusion folder that wai-font reads."""

WEIGHTS = {"unet": ("diffusion_pytorch_model.safetensors", "diffusion_pytorch_model.bin"),
           "vae": ("diffusion_pytorch_model.safetensors", "diffusion_pytorch_model.bin"),
           "text_encoder": ("model.safetensors", "pytorch_model.bin")}
"""The networks and the names of their weights file: safetensors, and the pickle it replaces."""

CONFIGS = {"unet": "config.json", "vae": "config.json", "text_encoder": "config.json",
           "scheduler": "scheduler_config.json"}
"""Config files that must be present, by subfolder."""

FOLDER_HINT = "a local diffusers folder (with unet/, vae/, text_encoder/, tokenizer/, scheduler/)"
"""How the error messages describe what ``--model DIR`` must point at."""

_HUB_ID = re.compile(r"^[A-Za-z0-9][\w.-]*/[\w.-]+$")
_WEIGHTS_ONLY_TORCH = (2, 6)
"""The first torch whose ``torch.load`` defaults to ``weights_only=True``."""


@dataclass(frozen=True)
class ModelSource:
    """A checked ``--model``: a local folder, or a hub id still to be downloaded (or found in the cache)."""

    model: str
    """The value as given."""
    folder: Path | None
    """The local diffusers folder; None for a hub id."""
    pickled: tuple[str, ...] = ()
    """Networks of the folder whose weights are ``.bin`` pickles (only when pickles were allowed)."""


def check_model_source(model: str, *, allow_pickle: bool = False) -> ModelSource:
    """Check ``--model`` without reading weights: a usable local folder, or a well-formed hub id.

    Raises:
        ModelError: the folder does not exist, is a file, lacks a subfolder or config, has a config that is
            not JSON, has pickled weights only (without ``allow_pickle``, or with a torch that would load
            them unrestricted), or the string is neither a folder nor a hub id.
    """
    path = Path(model).expanduser()
    try:
        exists = path.exists()
    except OSError as error:  # a name longer than the file system allows, a path through a file
        raise ModelError(f"Model path {str(path)[:80]}{'...' if len(str(path)) > 80 else ''} cannot be looked up "
                         f"({error.strerror}); pass --model DIR pointing at {FOLDER_HINT}, or a hub id such as "
                         f"{DEFAULT_MODEL}.") from None
    if exists:
        if not path.is_dir():
            raise ModelError(f"Model path {path} is a file, not a folder; pass --model DIR pointing at "
                             f"{FOLDER_HINT}, or a hub id such as {DEFAULT_MODEL}.")
        return ModelSource(model=model, folder=path, pickled=check_model_folder(path, allow_pickle=allow_pickle))
    if looks_like_path(model) or not _HUB_ID.match(model):
        raise ModelError(f"Model folder {path} does not exist; pass --model DIR pointing at {FOLDER_HINT}, or a "
                         f"hub id such as {DEFAULT_MODEL} (downloaded once with internet access).")
    return ModelSource(model=model, folder=None)


def check_model_folder(folder: Path, *, allow_pickle: bool, shown_as: str | None = None) -> tuple[str, ...]:
    """Check the layout, configs and weight formats of a diffusers folder; the networks stored as pickles.

    ``shown_as`` names the folder in messages (a hub id for a downloaded snapshot); default its path.
    """
    name = shown_as or f"Model folder {folder}"
    missing = [sub for sub in SUBFOLDERS if not (folder / sub).is_dir()]
    if missing:
        raise ModelError(f"{name} is not a diffusers Stable Diffusion folder: it has no "
                         f"{', '.join(sub + '/' for sub in missing)}; pass --model DIR pointing at {FOLDER_HINT}, "
                         f"or a hub id such as {DEFAULT_MODEL}.")
    for sub, config in CONFIGS.items():
        _check_json(folder / sub / config, name, sub)
    for config in sorted((folder / "tokenizer").glob("*.json")):
        _check_json(config, name, "tokenizer")
    pickled = []
    for network, files in WEIGHTS.items():
        kind = weights_kind(folder / network, files)
        if kind is None:
            raise ModelError(f"{name} has no weights in {network}/ (no {files[0]}); replace it with a "
                             f"complete copy, or pass --model DIR pointing at {FOLDER_HINT}.")
        if kind == "bin":
            pickled.append(network)
    if pickled and not allow_pickle:
        raise ModelError(f"{name} stores {', '.join(n + '/' for n in pickled)} as .bin pickles, which can run code "
                         "when loaded; convert them to .safetensors, or pass --allow-pickle if you trust the folder.")
    if pickled:
        check_pickle_safe_torch()
    return tuple(pickled)


def weights_kind(subfolder: Path, files: tuple[str, str]) -> str | None:
    """``"safetensors"``, ``"bin"`` (a pickle) or None: the weights format of one network (sharded too).

    A sharded network is of the kind of every shard its index names: an index called
    ``*.safetensors.index.json`` that names a ``.bin`` shard is a pickle, since the loader unpickles
    whatever the index names.
    """
    for kind, file in zip(("safetensors", "bin"), files):
        if (subfolder / file).is_file():
            return kind
        index = subfolder / f"{file}.index.json"
        if index.is_file():
            shards = _index_shards(index)
            return "safetensors" if shards and all(shard.endswith(".safetensors") for shard in shards) else "bin"
    return None


def _index_shards(index: Path) -> set[str]:
    """The shard files a sharded checkpoint's index names (refused when one lies outside its folder)."""
    value = _read_json(index, "weights index")
    weight_map = value.get("weight_map")
    if not isinstance(weight_map, dict) or not all(isinstance(v, str) for v in weight_map.values()):
        raise ModelError(f"{index} is not a weights index (no weight_map of file names); replace the folder with a "
                         f"complete copy, or pass --model DIR pointing at {FOLDER_HINT}.")
    shards = set(weight_map.values())
    outside = sorted(shard for shard in shards if "/" in shard or "\\" in shard or shard.startswith("."))
    if outside:
        raise ModelError(f"{index} names a shard outside its folder ({outside[0][:80]!r}); replace the folder with a "
                         f"complete copy, or pass --model DIR pointing at {FOLDER_HINT}.")
    return shards


def check_pickle_safe_torch() -> None:
    """Refuse to load pickles with a torch whose ``torch.load`` would run whatever a pickle names."""
    try:
        installed = version("torch")
    except PackageNotFoundError:
        installed = "0"
    numbers = tuple(int(part) for part in re.findall(r"\d+", installed)[:2])
    forced_off = os.environ.get("TORCH_FORCE_NO_WEIGHTS_ONLY_LOAD", "0").lower() in ("1", "y", "yes", "true")
    if numbers < _WEIGHTS_ONLY_TORCH or forced_off:
        why = ("TORCH_FORCE_NO_WEIGHTS_ONLY_LOAD is set" if forced_off
               else f"torch {installed} loads pickles without weights_only by default")
        raise ModelError(f"--allow-pickle needs a torch that loads pickles with weights_only ({why}); "
                         "install torch 2.6 or later and unset TORCH_FORCE_NO_WEIGHTS_ONLY_LOAD, or convert the "
                         "weights to .safetensors.")


def looks_like_path(model: str) -> bool:
    """True for strings a user means as a path: absolute, ./ ../ ~, backslashes, or more than one slash."""
    return model.startswith(("/", ".", "~")) or "\\" in model or model.count("/") > 1 or model.endswith("/")


MAX_CONFIG_BYTES = 64 << 20
"""A config, tokenizer or weights index is at most a few MiB (tokenizer.json: 3.6 MB); more is not one."""


def _read_json(path: Path, what: str) -> dict:
    """The JSON object at ``path``: a plain file (a link to one, as in the hub's cache, is followed) of at
    most :data:`MAX_CONFIG_BYTES`; never a device or a FIFO; one ModelError otherwise."""
    try:
        value = json.loads(read_plain_file(path, MAX_CONFIG_BYTES, follow_link=True))
    except FileNotFoundError:
        raise
    except RecursionError:
        raise ModelError(f"{path} ({what}) is nested too deeply to be one; replace the folder with a complete copy, "
                         f"or pass --model DIR pointing at {FOLDER_HINT}.") from None
    except (OSError, ValueError) as error:
        raise ModelError(f"{path} ({what}) cannot be read: {_first_line(error)}; replace the folder with a complete "
                         f"copy, or pass --model DIR pointing at {FOLDER_HINT}.") from None
    if not isinstance(value, dict):
        raise ModelError(f"{path} ({what}) is not a JSON object; replace the folder with a complete copy, or pass "
                         f"--model DIR pointing at {FOLDER_HINT}.")
    return value


def _check_json(path: Path, name: str, sub: str) -> None:
    try:
        value = json.loads(read_plain_file(path, MAX_CONFIG_BYTES, follow_link=True))
    except FileNotFoundError:
        raise ModelError(f"{name} has an unreadable {sub}/ (no {path.name}); replace it with a complete copy, or "
                         f"pass --model DIR pointing at {FOLDER_HINT}.") from None
    except RecursionError:
        raise ModelError(f"{name} has an unreadable {sub}/ ({path.name} is nested too deeply to be a config); "
                         f"replace it with a complete copy, or pass --model DIR pointing at {FOLDER_HINT}.") from None
    except (OSError, ValueError) as error:
        raise ModelError(f"{name} has an unreadable {sub}/ ({path.name} is not valid JSON: {_first_line(error)}); "
                         f"replace it with a complete copy, or pass --model DIR pointing at {FOLDER_HINT}.") from None
    if not isinstance(value, dict):
        raise ModelError(f"{name} has an unreadable {sub}/ ({path.name} is not a JSON object); replace it with a "
                         f"complete copy, or pass --model DIR pointing at {FOLDER_HINT}.")


def _first_line(error: BaseException) -> str:
    text = str(error).strip().splitlines()
    return text[0].rstrip(".") if text else type(error).__name__
