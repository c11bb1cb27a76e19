"""format_prompt and encode_prompts, on the tiny CLIP of wai_font/testing/tiny_model.py."""

from __future__ import annotations

from pathlib import Path

import pytest
import torch

from wai_font.errors import ConfigError
from wai_font.guidance import DEFAULT_PROMPT, SDComponents, encode_prompts, format_prompt, load_components

CPU = torch.device("cpu")


@pytest.fixture(scope="module")
def components(tiny_model_dir: Path) -> SDComponents:
    return load_components(str(tiny_model_dir), device=CPU, dtype=torch.float32)


def test_default_template_gives_the_papers_prompt() -> None:
    assert format_prompt(DEFAULT_PROMPT, "bear") == (
        "a bear. minimal flat 2d vector. lineal color. trending on artstation"
    )


def test_every_placeholder_is_filled_and_other_braces_are_kept() -> None:
    assert format_prompt("{concept} {x} {concept}", " teddy bear ") == "teddy bear {x} teddy bear"


def test_template_without_placeholder_is_refused() -> None:
    with pytest.raises(ConfigError, match=r"has no \{concept\} placeholder"):
        format_prompt("a drawing of a cat", "bear")


def test_blank_concept_is_refused() -> None:
    with pytest.raises(ConfigError, match="concept is empty"):
        format_prompt(DEFAULT_PROMPT, "  ")


def test_encode_shapes_and_no_grad(components: SDComponents) -> None:
    embeddings = encode_prompts(components.tokenizer, components.text_encoder, ["a bear", ""], CPU)
    assert embeddings.shape == (2, 77, 32)
    assert not embeddings.requires_grad
    assert torch.isfinite(embeddings).all()


def test_encode_distinguishes_prompts_and_repeats_itself(components: SDComponents) -> None:
    embeddings = encode_prompts(components.tokenizer, components.text_encoder, ["a bear", "a bear", "a cat"], CPU)
    assert torch.equal(embeddings[0], embeddings[1])
    assert not torch.allclose(embeddings[0], embeddings[2])


def test_long_prompt_is_truncated_to_77_tokens(components: SDComponents) -> None:
    embeddings = encode_prompts(components.tokenizer, components.text_encoder, ["bear " * 200], CPU)
    assert embeddings.shape == (1, 77, 32)


@pytest.mark.parametrize("prompts", ["a bear", []])
def test_encode_refuses_a_bare_string_or_nothing(components: SDComponents, prompts: object) -> None:
    with pytest.raises(ValueError, match="non-empty sequence"):
        encode_prompts(components.tokenizer, components.text_encoder, prompts, CPU)  # type: ignore[arg-type]
