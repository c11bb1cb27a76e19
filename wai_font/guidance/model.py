"""Loading Stable Diffusion's parts: a hub id or a local diffusers folder in, :class:`SDComponents` out.

Score distillation needs four pieces of a latent diffusion model and nothing of its sampling pipeline:

- the UNet, which predicts the noise ε̂_φ(z_t, t, y) in a noised latent;
- the VAE, whose encoder maps an image x to the latent z (its decoder is never used);
- the CLIP text encoder and tokenizer, which turn the prompt y into the UNet's cross-attention input;
- the scheduler's noise table ᾱ_t (``alphas_cumprod``), the only part of the scheduler SDS reads.

So each component is loaded on its own from its subfolder, the way a diffusers folder is laid out::

    model_index.json  unet/  vae/  text_encoder/  tokenizer/  scheduler/

``model`` is either such a folder or a Hugging Face hub id (default :data:`DEFAULT_MODEL`). Before any
weight is read, :func:`wai_font.model_source.check_model_source` checks the folder's layout, configs and
weight formats (safetensors only, unless pickles are allowed) without torch. A hub id is downloaded once
into the user's Hugging Face cache, only the files SDS needs (about 4 GB for SD 1.5, with the hub's
progress bars), and its snapshot then goes through the same folder check; no token is passed or logged
by wai-font. Any failure is one :class:`~wai_font.errors.ModelError` sentence that names the model and the
part, and says the ways to fix it: a missing or damaged file, a config diffusers cannot build a network
from, weights whose shapes do not fit the config, or networks that do not fit each other.

The scheduler is loaded as a ``DDPMScheduler`` whatever class the folder names (SD-1.5 ships PNDM): the
ᾱ_t table depends only on the betas, which both classes read from the same config keys.

While loading, the libraries' own log lines (the hub's retries, diffusers' config notes) and loading bars
are kept off the terminal unless wai-font's own logger is at DEBUG (``-vv``); the download's progress bars
stay on. diffusers, transformers and huggingface_hub are imported inside :func:`load_components`, so
importing this module is light.
"""

from __future__ import annotations

import contextlib
import logging
import pickle
import warnings
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

import torch

from wai_font.errors import ModelError
from wai_font.model_source import (DEFAULT_MODEL, FOLDER_HINT, SUBFOLDERS, WEIGHTS, check_model_folder,
                                   check_model_source)

if TYPE_CHECKING:
    from diffusers import AutoencoderKL, DDPMScheduler, UNet2DConditionModel
    from transformers import CLIPTextModel, CLIPTokenizer

logger = logging.getLogger(__name__)

__all__ = ["DEFAULT_MODEL", "SUBFOLDERS", "SDComponents", "load_components"]

_LIBRARIES = ("huggingface_hub", "diffusers", "transformers")
"""Libraries whose log lines (through handlers of their own) stay off the terminal while loading."""
_ABAR_SHAPE = "one value in (0, 1] per training step, as trained_betas or a beta schedule give"
_LOAD_ERRORS = (OSError, ValueError, TypeError, KeyError, AttributeError, RuntimeError, NotImplementedError,
                pickle.UnpicklingError, EOFError, RecursionError, OverflowError)
"""What diffusers and transformers raise for a missing file, a bad config value, a shape mismatch, weights
of another network (``Cannot copy out of meta tensor``: NotImplementedError) or a pickle that is not one."""


def _hub_patterns(pickles: bool) -> list[str]:
    """The files of a hub repo that SDS reads: configs, tokenizer, and one weights format per network."""
    patterns = ["model_index.json", "scheduler/*.json", "tokenizer/*", *(f"{n}/config.json" for n in WEIGHTS)]
    for network, files in WEIGHTS.items():
        file = files[1] if pickles else files[0]
        stem, ext = file.rsplit(".", 1)
        patterns += [f"{network}/{file}", f"{network}/{file}.index.json", f"{network}/{stem}-*-of-*.{ext}"]
    return patterns

@dataclass(frozen=True)
class SDComponents:
    """The parts of Stable Diffusion that score distillation uses, on one device, frozen (no grad)."""

    unet: UNet2DConditionModel
    """Noise predictor ε̂_φ(z_t, t, y), in eval mode."""
    vae: AutoencoderKL
    """Image <-> latent autoencoder; only its encoder is used."""
    text_encoder: CLIPTextModel
    """Prompt encoder; needed once, to embed the prompts."""
    tokenizer: CLIPTokenizer
    """Prompt tokenizer; pads to 77 tokens."""
    scheduler: DDPMScheduler
    """Noise schedule; SDS reads ``scheduler.alphas_cumprod`` (ᾱ_t, shape (1000,))."""


def load_components(model: str, *, device: torch.device, dtype: torch.dtype,
                    allow_pickle: bool = False) -> SDComponents:
    """Load UNet, VAE, text encoder, tokenizer and scheduler from a hub id or a diffusers folder.

    Args:
        model: a hub id such as :data:`DEFAULT_MODEL` (downloaded and cached by huggingface_hub), or the
            path of a local diffusers folder.
        device: where the networks go.
        dtype: weight dtype of the networks (see :func:`wai_font.guidance.resolve_precision`).
        allow_pickle: read ``.bin`` (pickle) weights where a network has no safetensors; needs a torch whose
            ``torch.load`` defaults to ``weights_only``.

    Returns:
        The components, in eval mode with ``requires_grad`` off.

    Raises:
        ModelError: the folder does not exist or lacks a part, a part cannot be read or built, its weights
            are pickles (without ``allow_pickle``), the parts do not fit each other, or the hub id is
            neither cached nor downloadable.
    """
    source = check_model_source(model, allow_pickle=allow_pickle)
    with _quiet_libraries():
        if source.folder is None:
            folder, name = _hub_snapshot(model, allow_pickle=allow_pickle), f"Model {model!r}"
        else:
            folder, name = source.folder, f"Model folder {source.folder}"
        pickled = check_model_folder(folder, allow_pickle=allow_pickle, shown_as=name)
        logger.info("loading the model %s", model)
        with _no_loading_bars():
            components = _load(folder, name, pickled, device=device, dtype=dtype)
    _check_parts_fit(components, name)
    return components


def _hub_snapshot(hub_id: str, *, allow_pickle: bool) -> Path:
    """The local snapshot of ``hub_id`` with the files SDS needs: from the cache, else downloaded once."""
    import huggingface_hub

    try:
        cached = Path(huggingface_hub.snapshot_download(hub_id, allow_patterns=_hub_patterns(False),
                                                        local_files_only=True))
        check_model_folder(cached, allow_pickle=allow_pickle)
        return cached
    except (OSError, ValueError, ModelError) as error:
        logger.debug("%s is not complete in the cache: %r", hub_id, error)
    logger.info("downloading the model %s from the Hugging Face hub into its cache (once; SD 1.5 is about 4 GB)",
                hub_id)
    try:
        folder = Path(huggingface_hub.snapshot_download(hub_id, allow_patterns=_hub_patterns(False)))
        if allow_pickle and any(not any((folder / n).glob("*.safetensors")) for n in WEIGHTS):
            folder = Path(huggingface_hub.snapshot_download(hub_id, allow_patterns=_hub_patterns(True)))
    except Exception as error:  # the hub raises OSError, httpx and its own HfHubHTTPError subclasses
        logger.debug("downloading %s failed: %r", hub_id, error)
        raise ModelError(
            f"Stable Diffusion model {hub_id!r} is not in the local Hugging Face cache and could not be "
            f"downloaded; run once with internet access so the hub id is cached, or pass --model DIR "
            f"pointing at {FOLDER_HINT}."
        ) from None
    return folder


def _load(folder: Path, name: str, pickled: tuple[str, ...], *, device: torch.device,
          dtype: torch.dtype) -> SDComponents:
    from diffusers import AutoencoderKL, DDPMScheduler, UNet2DConditionModel
    from transformers import CLIPTextModel, CLIPTokenizer

    def weights(network: str) -> dict[str, Any]:
        return {"torch_dtype": dtype, "use_safetensors": network not in pickled}

    unet = _load_part(UNet2DConditionModel, folder, name, "unet", **weights("unet"))
    vae = _load_part(AutoencoderKL, folder, name, "vae", **weights("vae"))
    text_encoder = _load_part(CLIPTextModel, folder, name, "text_encoder", **weights("text_encoder"))
    # The Rust tokenizers library reports a tokenizer.json of the wrong shape as a bare Exception.
    tokenizer = _load_part(CLIPTokenizer, folder, name, "tokenizer", also=(Exception,))
    scheduler = _load_part(DDPMScheduler, folder, name, "scheduler")
    positions = text_encoder.config.max_position_embeddings
    length = tokenizer.model_max_length  # without tokenizer_config.json it is 10**30
    if not (isinstance(length, int) and 1 <= length <= positions):
        length = length if isinstance(length, (int, float)) else repr(length)[:20]
        raise ModelError(f"{name} has an unreadable tokenizer/ (it pads prompts to {length} "
                         f"tokens, the text encoder reads at most {positions}: is tokenizer_config.json missing?); "
                         f"replace it with a complete copy, or pass --model DIR pointing at {FOLDER_HINT}, or a hub "
                         f"id such as {DEFAULT_MODEL}.")
    abar = getattr(scheduler, "alphas_cumprod", None)
    if not (isinstance(abar, torch.Tensor) and abar.dim() == 1 and abar.numel() >= 2 and bool(
            torch.isfinite(abar).all()) and bool(((abar > 0) & (abar <= 1)).all())):
        raise ModelError(f"{name} has an unreadable scheduler/ (its noise table is not {_ABAR_SHAPE}); replace it "
                         f"with a complete copy, or pass --model DIR pointing at {FOLDER_HINT}, or a hub id such "
                         f"as {DEFAULT_MODEL}.")
    for subfolder, network in (("unet", unet), ("vae", vae), ("text_encoder", text_encoder)):
        if any(parameter.is_meta for parameter in network.parameters()):  # weights that lack what the config needs
            raise ModelError(f"{name} has an unreadable {subfolder}/ (its weights lack parameters its config asks "
                             "for: weights of another network?); replace it with a complete copy, or pass --model "
                             f"DIR pointing at {FOLDER_HINT}, or a hub id such as {DEFAULT_MODEL}.")
        network.to(device).eval().requires_grad_(False)
    return SDComponents(unet=unet, vae=vae, text_encoder=text_encoder, tokenizer=tokenizer, scheduler=scheduler)


def _load_part(loader: Any, folder: Path, name: str, subfolder: str, *,
               also: tuple[type[Exception], ...] = (), **options: Any) -> Any:
    """``loader.from_pretrained(folder, subfolder=...)`` with its failures turned into one ModelError.

    ``also``: further exception types this loader raises for a damaged file.
    """
    from huggingface_hub import errors as hub_errors
    from safetensors import SafetensorError

    # transformers checks config fields through the hub's strict dataclasses (hidden_size = "").
    strict = getattr(hub_errors, "StrictDataclassError", SafetensorError)
    try:
        return loader.from_pretrained(str(folder), subfolder=subfolder, **options)
    except (*_LOAD_ERRORS, SafetensorError, strict, *also) as error:
        logger.debug("loading %s/%s failed: %r", folder, subfolder, error)
        raise ModelError(
            f"{name} has an unreadable {subfolder}/ ({_first_line(error)}); replace it with a complete copy, "
            f"or pass --model DIR pointing at {FOLDER_HINT}, or a hub id such as {DEFAULT_MODEL}."
        ) from None


def _check_parts_fit(components: SDComponents, name: str) -> None:
    """The parts must fit each other: text width = the UNet's cross-attention width, VAE latent = UNet input."""
    text_width = components.text_encoder.config.hidden_size
    cross_width = components.unet.config.cross_attention_dim
    latent, unet_in = components.vae.config.latent_channels, components.unet.config.in_channels
    if text_width != cross_width or latent != unet_in:
        raise ModelError(
            f"{name} has parts that do not fit together (text encoder width {text_width}, UNet cross-attention "
            f"width {cross_width}, VAE latent channels {latent}, UNet input channels {unet_in}); use one "
            f"complete Stable Diffusion v1.x folder, or a hub id such as {DEFAULT_MODEL}."
        )


@contextlib.contextmanager
def _quiet_libraries() -> Iterator[None]:
    """Keep the hub's, diffusers' and transformers' log lines off the terminal, unless wai-font is at DEBUG.

    They print through handlers of their own, so only their loggers' levels silence them: the hub's six
    "Retrying in 1s" lines would otherwise come before wai-font's one error line. Loading SD-1.5's PNDM
    scheduler config as DDPM, for one, warns about keys DDPM does not use.
    """
    if logger.isEnabledFor(logging.DEBUG):
        yield
        return
    loggers = [logging.getLogger(library) for library in _LIBRARIES]
    saved = [library.level for library in loggers]
    for library in loggers:
        library.setLevel(logging.CRITICAL + 1)
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", FutureWarning)
            warnings.simplefilter("ignore", UserWarning)
            yield
    finally:
        for library, level in zip(loggers, saved):
            library.setLevel(level)


@contextlib.contextmanager
def _no_loading_bars() -> Iterator[None]:
    """Switch off diffusers' and transformers' loading bars (not the hub's download bars), then restore them."""
    import diffusers.utils.logging as diffusers_logging
    import transformers.utils.logging as transformers_logging

    modules = (diffusers_logging, transformers_logging)
    saved = [module.is_progress_bar_enabled() for module in modules]
    for module in modules:
        module.disable_progress_bar()
    try:
        yield
    finally:
        for module, enabled in zip(modules, saved):
            if enabled:
                module.enable_progress_bar()


def _first_line(error: BaseException) -> str:
    if "ignore_mismatched_sizes" in str(error):  # transformers points at a report it logged (hidden here)
        return "its weights' shapes do not fit its config.json"
    text = str(error).strip().splitlines()
    return text[0].rstrip(".") if text else type(error).__name__
