"""benchmarks/sd15.py: the kept configs rebuild SD-1.5's architecture exactly (parameter counts)."""

from __future__ import annotations

import pytest
import torch

from benchmarks.sd15 import PARAMETER_COUNTS, build_sd15, count_parameters
from wai_font.guidance import ScoreDistillation, SDSConfig


@pytest.mark.parametrize("device", ["meta", pytest.param("cpu", marks=pytest.mark.slow)])
def test_parameter_counts_match_the_released_checkpoints(device: str) -> None:
    components = build_sd15(device=torch.device(device), dtype=torch.float32)
    counts = {name: count_parameters(getattr(components, name)) for name in PARAMETER_COUNTS}
    assert counts == PARAMETER_COUNTS


def test_scheduler_has_sd15_noise_table() -> None:
    scheduler = build_sd15(device=torch.device("meta"), dtype=torch.float32).scheduler
    assert scheduler.alphas_cumprod.shape == (1000,)
    assert scheduler.alphas_cumprod[0].item() == pytest.approx(1 - 0.00085)
    assert scheduler.alphas_cumprod[-1].item() == pytest.approx(0.0047, abs=1e-4)


@pytest.mark.slow
def test_full_size_bf16_step_on_cpu_is_finite() -> None:
    components = build_sd15(device=torch.device("cpu"), dtype=torch.float32)
    sds = ScoreDistillation.from_components(
        components, prompt="a bear", config=SDSConfig(), autocast_dtype=torch.bfloat16
    )
    images = torch.rand(1, 3, 256, 256, requires_grad=True)
    sds(images, torch.Generator().manual_seed(0)).loss.backward()
    assert images.grad is not None and torch.isfinite(images.grad).all() and images.grad.abs().sum() > 0
