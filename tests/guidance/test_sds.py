"""ScoreDistillation on the tiny random SD: the gradient is SDS's closed form, batched, seeded, in range."""

from __future__ import annotations

import gc
import weakref
from pathlib import Path

import pytest
import torch

from wai_font.errors import ConfigError
from wai_font.guidance import SDComponents, ScoreDistillation, SDSConfig, load_components, sds_weight

CPU = torch.device("cpu")
SIZE = 128  # a 16x16 latent: every test below holds at 512 px too, and runs much faster here


@pytest.fixture(scope="module")
def components(tiny_model_dir: Path) -> SDComponents:
    return load_components(str(tiny_model_dir), device=CPU, dtype=torch.float32)


def make_sds(
    components: SDComponents, config: SDSConfig = SDSConfig(), autocast_dtype: torch.dtype | None = None
) -> ScoreDistillation:
    return ScoreDistillation.from_components(
        components, prompt="a bear", config=config, autocast_dtype=autocast_dtype
    )


def images(batch: int, seed: int = 0, size: int = SIZE) -> torch.Tensor:
    return torch.rand(batch, 3, size, size, generator=torch.Generator().manual_seed(seed)).requires_grad_(True)


def seeded(seed: int) -> torch.Generator:
    return torch.Generator().manual_seed(seed)


def test_smoke_at_512_px(components: SDComponents) -> None:
    picture = images(1, size=512)
    output = make_sds(components).step(picture, seeded(0))
    output.loss.backward()
    assert output.loss.shape == () and output.timesteps.shape == (1,) and output.grad_norm.shape == (1,)
    assert picture.grad is not None and picture.grad.shape == (1, 3, 512, 512)
    assert torch.isfinite(picture.grad).all() and picture.grad.abs().sum() > 0


@pytest.mark.parametrize("shape", [(3, 64, 64), (1, 3, 64), (1, 3, 60, 64), (1, 1, 64, 64)])
def test_bad_image_shape(components: SDComponents, shape: tuple[int, ...]) -> None:
    with pytest.raises(ValueError, match=r"images must have shape \(B, 3, H, W\)"):
        make_sds(components)(torch.rand(shape), seeded(0))


@pytest.mark.parametrize(
    ("options", "message"),
    [
        ({"t_min": 500, "t_max": 400}, "timestep range"),
        ({"t_min": -1}, "timestep range"),
        ({"guidance_scale": -1.0}, "Guidance scale"),
        ({"latent_scale": 0.0}, "Latent scale"),
    ],
)
def test_bad_config(options: dict[str, object], message: str) -> None:
    with pytest.raises(ConfigError, match=message):
        SDSConfig(**options)  # type: ignore[arg-type]


def test_t_max_beyond_the_schedule_is_refused(components: SDComponents) -> None:
    with pytest.raises(ConfigError, match="beyond the model's 1000 training timesteps"):
        make_sds(components, SDSConfig(t_max=1000))


def test_unknown_weighting_is_refused() -> None:
    with pytest.raises(ConfigError, match="sds, uniform, one_minus_abar"):
        SDSConfig(weighting="snr")  # type: ignore[arg-type]


@pytest.mark.parametrize("batch", [2, 4])
def test_batches_draw_one_timestep_per_element(components: SDComponents, batch: int) -> None:
    sds = make_sds(components)
    picture = images(batch)
    latents = sds.encode(picture, seeded(1))
    output = sds.step_latents(latents, seeded(1))
    output.loss.backward()
    assert latents.shape == (batch, 4, SIZE // 8, SIZE // 8)
    assert output.timesteps.shape == (batch,) and output.timesteps.unique().numel() == batch
    assert output.grad_norm.shape == (batch,) and (output.grad_norm > 0).all()
    assert picture.grad is not None and torch.isfinite(picture.grad).all()
    assert (picture.grad.flatten(1).abs().sum(dim=1) > 0).all()


@pytest.mark.parametrize(
    ("weighting", "guidance_scale"), [("sds", 100.0), ("uniform", 7.5), ("one_minus_abar", 1.0)]
)
def test_latent_gradient_is_the_closed_form(
    components: SDComponents, weighting: str, guidance_scale: float
) -> None:
    config = SDSConfig(weighting=weighting, guidance_scale=guidance_scale)  # type: ignore[arg-type]
    sds = make_sds(components, config)
    generator = seeded(3)
    latents = sds.encode(images(2), generator).detach().requires_grad_(True)
    state = generator.get_state()
    output = sds.step_latents(latents, generator)
    output.loss.backward()

    # replay the documented draws (each element's t, then each element's eps) and run the UNet once per
    # branch, not as one CFG batch
    replay = torch.Generator().set_state(state)
    timesteps = torch.cat([torch.randint(50, 949, (1,), generator=replay) for _ in range(2)])
    eps = torch.stack([torch.randn(latents.shape[1:], generator=replay) for _ in range(2)])
    abar = components.scheduler.alphas_cumprod[timesteps].view(2, 1, 1, 1)
    noised = abar.sqrt() * latents.detach() + (1 - abar).sqrt() * eps
    embeddings = {
        prompt: components.text_encoder(
            components.tokenizer([prompt], padding="max_length", max_length=77, return_tensors="pt").input_ids
        )[0].expand(2, -1, -1)
        for prompt in ("a bear", "")
    }
    with torch.no_grad():
        eps_cond = components.unet(noised, timesteps, encoder_hidden_states=embeddings["a bear"]).sample
        eps_uncond = components.unet(noised, timesteps, encoder_hidden_states=embeddings[""]).sample
    eps_hat = eps_uncond + guidance_scale * (eps_cond - eps_uncond)
    w = {"sds": abar.sqrt() * (1 - abar), "uniform": torch.ones_like(abar), "one_minus_abar": 1 - abar}[weighting]
    batch, _, height, width = latents.shape
    expected = w * (eps_hat - eps) / (batch * height * width)

    assert torch.equal(output.timesteps, timesteps)
    assert latents.grad is not None
    torch.testing.assert_close(latents.grad, expected, rtol=1e-4, atol=1e-6)
    torch.testing.assert_close(output.grad_norm, (w * (eps_hat - eps)).flatten(1).norm(dim=1), rtol=1e-4, atol=1e-6)


def test_same_seed_same_result_other_seed_differs(components: SDComponents) -> None:
    sds = make_sds(components)
    results = []
    for seed in (7, 7, 8):
        picture = images(2)
        loss = sds(picture, seeded(seed)).loss
        loss.backward()
        results.append((loss.detach(), picture.grad))
    assert torch.equal(results[0][0], results[1][0]) and torch.equal(results[0][1], results[1][1])
    assert not torch.equal(results[0][1], results[2][1])


def test_timesteps_stay_in_the_inclusive_range(components: SDComponents) -> None:
    latents = torch.zeros(300, 4, 4, 4)
    drawn = make_sds(components).step_latents(latents, seeded(0)).timesteps
    assert drawn.min() >= 50 and drawn.max() <= 948
    narrow = make_sds(components, SDSConfig(t_min=10, t_max=12)).step_latents(latents, seeded(0)).timesteps
    assert set(narrow.tolist()) == {10, 11, 12}


def test_weighting_functions() -> None:
    abar = torch.tensor([0.0, 0.25, 1.0])
    torch.testing.assert_close(sds_weight(abar, "sds"), torch.tensor([0.0, 0.375, 0.0]))
    torch.testing.assert_close(sds_weight(abar, "uniform"), torch.ones(3))
    torch.testing.assert_close(sds_weight(abar, "one_minus_abar"), torch.tensor([1.0, 0.75, 0.0]))


def test_latent_scale_comes_from_the_vae_unless_set(components: SDComponents) -> None:
    picture = images(1)
    default = make_sds(components)
    unit = make_sds(components, SDSConfig(latent_scale=1.0))
    assert default.latent_scale == pytest.approx(0.18215)
    torch.testing.assert_close(default.encode(picture, seeded(0)), 0.18215 * unit.encode(picture, seeded(0)))


def test_bf16_autocast_on_cpu_runs_and_stays_finite(components: SDComponents) -> None:
    sds = make_sds(components, autocast_dtype=torch.bfloat16)
    picture = images(2)
    output = sds.step(picture, seeded(0))
    output.loss.backward()
    assert output.loss.dtype == torch.float32 and torch.isfinite(output.loss)
    assert picture.grad is not None and torch.isfinite(picture.grad).all() and picture.grad.abs().sum() > 0


def test_text_encoder_and_vae_decoder_are_not_retained(tiny_model_dir: Path) -> None:
    components = load_components(str(tiny_model_dir), device=CPU, dtype=torch.float32)
    sds = make_sds(components)
    text_encoder, decoder = weakref.ref(components.text_encoder), weakref.ref(components.vae.decoder)
    del components
    gc.collect()
    assert text_encoder() is None and decoder() is None
    assert torch.isfinite(sds(images(1), seeded(0)).loss)


def test_encode_gradcheck(tiny_model_dir: Path) -> None:
    components = load_components(str(tiny_model_dir), device=CPU, dtype=torch.float64)
    sds = make_sds(components)
    picture = torch.rand(1, 3, 16, 16, dtype=torch.float64, requires_grad=True)
    assert torch.autograd.gradcheck(lambda x: sds.encode(x, seeded(0)), (picture,), fast_mode=True)
