"""TINY: a tiny random Stable Diffusion, saved as a diffusers folder, for runs that must not download weights.

    python -m wai_font.testing.tiny_model DIR      # about 7 MB, seconds, no network
    wai-font build FONT --concept bear --glyphs B --model DIR

The tests build it for every session (``tests/conftest.py``), and the README's proof was made with it
(``--model TINY`` there is this folder). Its weights are random: a build guided by it runs every stage of
the real one (guidance, the loop, the font, the proof) in seconds on a CPU, but the score it gives means
nothing, so the glyph moves without turning into the concept; only the angle and tone losses keep it a
letter. It is for trying the tool and its tests, never for results.

Every component has SD-1.5's *kind* and interfaces but toy widths, so a whole score-distillation step at
512x512 runs on a CPU in well under a second:

- UNet2DConditionModel with block_out_channels (32, 64) (1.4 M parameters);
- AutoencoderKL with four encoder blocks, so it downsamples by 8 like SD's VAE (512 px -> 64x64x4 latent);
- a 2-layer CLIPTextModel of width 32;
- a byte-level CLIP tokenizer: 256 byte symbols, their 256 end-of-word forms, and the two specials, no merges
  (514 tokens; transformers 5 ignores ``vocab_file=``, so the vocabulary is passed as ``vocab=``);
- DDPMScheduler with SD-1.5's scaled-linear betas.

The folder is written with ``StableDiffusionPipeline.save_pretrained``, i.e. the layout a user's
``--model DIR`` has, and tests load it back through :func:`wai_font.guidance.load_components`. The same
seed gives the same weights, so every folder it makes is the same model (the same cache keys).
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Sequence
from pathlib import Path

from wai_font.errors import OutputError, WaiFontError
from wai_font.extras import require_generate

TINY_SEED = 0
"""Seed of the random weights: the same fixture bytes on every run."""


def byte_level_vocab() -> dict[str, int]:
    """CLIP's byte-to-unicode alphabet, its end-of-word forms and the two specials, as token -> id."""
    printable = list(range(ord("!"), ord("~") + 1)) + list(range(ord("¡"), ord("¬") + 1))
    printable += list(range(ord("®"), ord("ÿ") + 1))
    symbols = {byte: chr(byte) for byte in printable}
    shifted = 0
    for byte in range(256):
        if byte not in symbols:
            symbols[byte] = chr(256 + shifted)
            shifted += 1
    alphabet = [symbols[byte] for byte in range(256)]
    tokens = alphabet + [symbol + "</w>" for symbol in alphabet] + ["<|startoftext|>", "<|endoftext|>"]
    return {token: index for index, token in enumerate(tokens)}


def save_tiny_sd(directory: Path) -> Path:
    """Build the tiny random SD components and save them as a diffusers folder.

    Args:
        directory: an existing, empty folder; it receives ``model_index.json`` and the subfolders
            ``unet/ vae/ text_encoder/ tokenizer/ scheduler/``.

    Returns:
        ``directory``, for chaining into ``load_components(str(...))``.
    """
    import torch
    from diffusers import (
        AutoencoderKL,
        DDPMScheduler,
        StableDiffusionPipeline,
        UNet2DConditionModel,
    )
    from transformers import CLIPTextConfig, CLIPTextModel, CLIPTokenizer

    vocab = byte_level_vocab()
    with torch.random.fork_rng(devices=[]):
        torch.manual_seed(TINY_SEED)
        unet = UNet2DConditionModel(
            block_out_channels=(32, 64),
            layers_per_block=2,
            sample_size=64,
            in_channels=4,
            out_channels=4,
            down_block_types=("DownBlock2D", "CrossAttnDownBlock2D"),
            up_block_types=("CrossAttnUpBlock2D", "UpBlock2D"),
            cross_attention_dim=32,
            attention_head_dim=8,
            norm_num_groups=32,
        )
        vae = AutoencoderKL(
            in_channels=3,
            out_channels=3,
            latent_channels=4,
            block_out_channels=(8, 16, 32, 32),
            layers_per_block=1,
            norm_num_groups=8,
            down_block_types=("DownEncoderBlock2D",) * 4,
            up_block_types=("UpDecoderBlock2D",) * 4,
            sample_size=512,
        )
        text_encoder = CLIPTextModel(
            CLIPTextConfig(
                bos_token_id=vocab["<|startoftext|>"],
                eos_token_id=vocab["<|endoftext|>"],
                pad_token_id=vocab["<|endoftext|>"],
                hidden_size=32,
                intermediate_size=37,
                num_attention_heads=4,
                num_hidden_layers=2,
                vocab_size=len(vocab),
                max_position_embeddings=77,
                projection_dim=32,
                hidden_act="quick_gelu",
            )
        )
    tokenizer = CLIPTokenizer(vocab=vocab, merges=[], model_max_length=77)
    scheduler = DDPMScheduler(
        beta_start=0.00085,
        beta_end=0.012,
        beta_schedule="scaled_linear",
        num_train_timesteps=1000,
        clip_sample=False,
        steps_offset=1,
    )
    pipeline = StableDiffusionPipeline(
        vae=vae,
        text_encoder=text_encoder,
        tokenizer=tokenizer,
        unet=unet,
        scheduler=scheduler,
        safety_checker=None,
        feature_extractor=None,
        requires_safety_checker=False,
    )
    pipeline.save_pretrained(directory)
    return directory


def main(argv: Sequence[str] | None = None) -> int:
    """``python -m wai_font.testing.tiny_model DIR``: write the tiny model into DIR (new, or empty)."""
    parser = argparse.ArgumentParser(prog="python -m wai_font.testing.tiny_model",
                                     description="Write TINY, a tiny random Stable Diffusion for trying wai-font and its "
                                                 "tests offline (its glyphs do not turn into the concept).")
    parser.add_argument("directory", type=Path, metavar="DIR", help="folder to create (or an empty one)")
    folder = parser.parse_args(argv).directory
    try:
        require_generate("python -m wai_font.testing.tiny_model")
        if folder.exists() and (not folder.is_dir() or any(folder.iterdir())):
            raise OutputError(f"{folder} exists and is not an empty folder; give a new folder for the tiny model",
                              path=folder)
        folder.mkdir(parents=True, exist_ok=True)
        save_tiny_sd(folder)
    except WaiFontError as error:
        sys.stderr.write(f"error: {error}\n")
        return error.exit_code
    sys.stdout.write(f"wrote {folder}: TINY, a tiny random Stable Diffusion; use it with --model {folder} "
                     "(random weights: every stage runs, no concept appears)\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
