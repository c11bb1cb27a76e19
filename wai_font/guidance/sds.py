"""Score distillation sampling (SDS): a frozen text-to-image diffusion model as a loss on an image.

DreamFusion's observation, used by Word-As-Image: to pull a differentiable image x = g(θ) (here, a rendered
glyph with control points θ) towards what a diffusion model expects for a prompt y, noise its latent, ask the
model for the noise, and push the latent along the model's correction. With

    z       = latent_scale * E(2x - 1)          VAE encoder E, one posterior sample; ``z``
    t       ~ U{t_min, ..., t_max}               one timestep per batch element; ``timesteps``
    ε       ~ N(0, I)                            fresh noise; ``eps``
    ᾱ_t     = prod_{s<=t} (1 - β_s)              the scheduler's ``alphas_cumprod[t]``; ``abar``
    z_t     = sqrt(ᾱ_t) z + sqrt(1 - ᾱ_t) ε      the noised latent; ``z_t``
    ε̂_φ(z_t, t, y) = ε_u + s (ε_c - ε_u)        UNet noise prediction under classifier-free guidance with
                                                 scale s (``guidance_scale``), unconditional ε_u (empty or
                                                 negative prompt) and conditional ε_c; ``eps_hat``
    w(t)    = sqrt(ᾱ_t) (1 - ᾱ_t)               the timestep weighting; ``w``

the SDS gradient is

    ∇_θ L_SDS = E_{t,ε} [ w(t) (ε̂_φ(z_t, t, y) − ε) ∂z/∂x ∂x/∂θ ]

with no backpropagation through the UNet. It is delivered to autograd as a surrogate loss whose gradient with
respect to z is exactly the bracket, averaged over the batch and latent pixels (docs/method.md):

    loss = mean_{b,i,j} Σ_c ( w (eps_hat - eps) ).detach()[b,c,i,j] * z[b,c,i,j]
    ∂loss/∂z = w (eps_hat - eps) / (B h w)

That normalisation fixes SDS's weight against the angle and tone losses, so it is part of the method. The
loss *value* means nothing (shifting z by a constant changes it, not its gradient), so nothing shows it:
:class:`SDSOutput` carries the timesteps and the per-element residual norm, which the loop reports
instead (docs/method.md).

Batches hold several glyphs or augmented views: each element draws its own t, and the UNet runs once on the
classifier-free-guidance batch of 2B latents (B unconditional, then B conditional).

Precision: the networks may run in fp16/bf16 (weights or autocast, see :mod:`wai_font.guidance.precision`);
the latent, the noise, the guidance combination and the residual ``w * (eps_hat - eps)`` are fp32.

Randomness comes only from the ``generators`` argument, one ``torch.Generator`` per batch element (or
one for all: the elements draw from it one after the other): element ``b``'s VAE
posterior noise, timestep and eps come from ``generators[b]`` alone, in this order over the batch: every
element's posterior noise, then every element's timestep, then every element's eps. An element's draws
are then the same whatever else is in its batch (a glyph optimised alone or with others). Each is drawn
on the generators' device in fp32 and moved to the networks' device, so a CPU generator gives the same
numbers whichever device the model is on.
"""

from __future__ import annotations

import contextlib
import logging
from dataclasses import dataclass
from typing import TYPE_CHECKING, Literal

import torch

from wai_font.augment import Generators, per_element
from wai_font.errors import ConfigError, ModelError
from wai_font.guidance.model import SDComponents
from wai_font.guidance.prompts import encode_prompts

if TYPE_CHECKING:
    from diffusers import AutoencoderKL, UNet2DConditionModel

logger = logging.getLogger(__name__)

Weighting = Literal["sds", "uniform", "one_minus_abar"]

SD_LATENT_SCALE = 0.18215
"""SD-1.x's latent scaling factor, used when the VAE config does not name one."""


@dataclass(frozen=True)
class SDSConfig:
    """Score-distillation settings (the paper's values by default)."""

    guidance_scale: float = 100.0
    """Classifier-free guidance scale s in ``eps_u + s * (eps_c - eps_u)``; 100 as in DreamFusion/Word-As-Image."""
    t_min: int = 50
    """Smallest timestep drawn (included)."""
    t_max: int = 948
    """Largest timestep drawn (included): t ~ U{t_min, ..., t_max}, i.e. U{50..948} by default (docs/method.md)."""
    weighting: Weighting = "sds"
    """w(t): ``sds`` sqrt(ᾱ_t)(1 - ᾱ_t) (Word-As-Image), ``uniform`` 1, ``one_minus_abar`` 1 - ᾱ_t
    (DreamFusion)."""
    latent_scale: float | None = None
    """Factor from VAE posterior sample to latent z; None reads ``vae.config.scaling_factor`` (0.18215 for SD-1.5)."""

    def __post_init__(self) -> None:
        # Messages name the fields as {field:NAME} (wai_font.errors): a front end shows its own flag.
        if isinstance(self.t_min, bool) or not isinstance(self.t_min, int) or not isinstance(self.t_max, int) \
                or not 0 <= self.t_min <= self.t_max:
            raise ConfigError(
                f"SDS timestep range {{field:t_min}}={self.t_min}, {{field:t_max}}={self.t_max} is empty or negative; "
                f"choose integers 0 <= t_min <= t_max.", option="t_min"
            )
        if isinstance(self.guidance_scale, bool) or not isinstance(self.guidance_scale, int | float) \
                or not 0 <= self.guidance_scale < float("inf"):
            raise ConfigError(f"Guidance scale ({{field:guidance_scale}}) {self.guidance_scale} must be a finite "
                              "number >= 0 (the paper uses 100).", option="guidance_scale")
        if self.latent_scale is not None and not 0 < self.latent_scale < float("inf"):
            raise ConfigError(f"Latent scale ({{field:latent_scale}}) {self.latent_scale} must be a finite number > 0 "
                              "(SD-1.5 uses 0.18215).", option="latent_scale")
        sds_weight(torch.zeros(1), self.weighting)


@dataclass(frozen=True)
class SDSOutput:
    """One score-distillation evaluation."""

    loss: torch.Tensor
    """Scalar surrogate whose gradient is the SDS gradient; its value is not meaningful. Shape: ()."""
    timesteps: torch.Tensor
    """The timestep drawn for each batch element. Shape: (B,), int64."""
    grad_norm: torch.Tensor
    """L2 norm of w(t) (eps_hat - eps) per batch element, before the 1/(B h w) normalisation. Shape: (B,)."""


def sds_weight(abar: torch.Tensor, weighting: Weighting) -> torch.Tensor:
    """The timestep weighting w(t) as a function of ᾱ_t.

    Shape:
        abar: any; returns the same shape.
    """
    match weighting:
        case "sds":
            return abar.sqrt() * (1.0 - abar)
        case "uniform":
            return torch.ones_like(abar)
        case "one_minus_abar":
            return 1.0 - abar
        case _:
            raise ConfigError(
                f"Unknown SDS weighting {weighting!r}; choose one of sds, uniform, one_minus_abar."
            )


class ScoreDistillation:
    """The SDS loss for one prompt, holding only what the loop needs: UNet, VAE encoder, two embeddings.

    Args:
        unet: noise predictor, frozen.
        vae: autoencoder; only its encoder (and quant conv) is kept, so the decoder can be freed.
        alphas_cumprod: ᾱ_t for t = 0 .. T-1. Shape: (T,).
        cond: embedding of the prompt. Shape: (1, L, D).
        uncond: embedding of the empty or negative prompt. Shape: (1, L, D).
        config: timestep range, guidance scale, weighting, latent scale.
        autocast_dtype: if given, the VAE encoder and UNet run under ``torch.autocast`` in this dtype.
    """

    def __init__(
        self,
        unet: UNet2DConditionModel,
        vae: AutoencoderKL,
        alphas_cumprod: torch.Tensor,
        cond: torch.Tensor,
        uncond: torch.Tensor,
        config: SDSConfig,
        autocast_dtype: torch.dtype | None = None,
    ) -> None:
        if cond.dim() != 3 or cond.shape[0] != 1 or cond.shape != uncond.shape:
            raise ValueError(f"cond and uncond must both have shape (1, L, D), got {cond.shape} and {uncond.shape}")
        if config.t_max >= alphas_cumprod.shape[0]:
            raise ConfigError(
                f"SDS t_max={config.t_max} is beyond the model's {alphas_cumprod.shape[0]} training timesteps; "
                f"choose t_max <= {alphas_cumprod.shape[0] - 1}."
            )
        self.unet = unet
        self.encoder = vae.encoder
        self.quant_conv = getattr(vae, "quant_conv", None)
        self.config = config
        self.autocast_dtype = autocast_dtype
        self.device = next(unet.parameters()).device
        self.unet_dtype = next(unet.parameters()).dtype
        self.vae_dtype = next(vae.encoder.parameters()).dtype
        self.alphas_cumprod = alphas_cumprod.detach().to(self.device, torch.float32)
        self.cond = cond.detach().to(self.device, self.unet_dtype)
        self.uncond = uncond.detach().to(self.device, self.unet_dtype)
        if config.latent_scale is not None:
            self.latent_scale = config.latent_scale
        else:
            self.latent_scale = float(getattr(vae.config, "scaling_factor", None) or SD_LATENT_SCALE)
        logger.debug("SDS latent scale %g, guidance %g, t in [%d, %d]", self.latent_scale,
                     config.guidance_scale, config.t_min, config.t_max)

    @classmethod
    def from_components(
        cls,
        components: SDComponents,
        *,
        prompt: str,
        negative_prompt: str = "",
        config: SDSConfig,
        autocast_dtype: torch.dtype | None = None,
    ) -> ScoreDistillation:
        """Embed ``prompt`` and ``negative_prompt`` once and keep neither the text encoder nor the VAE decoder."""
        device = next(components.text_encoder.parameters()).device
        embeddings = encode_prompts(components.tokenizer, components.text_encoder, [prompt, negative_prompt], device)
        cond, uncond = embeddings.chunk(2)
        return cls(
            components.unet,
            components.vae,
            components.scheduler.alphas_cumprod,
            cond,
            uncond,
            config,
            autocast_dtype=autocast_dtype,
        )

    def __call__(self, images: torch.Tensor, generators: Generators) -> SDSOutput:
        """:meth:`step`: the optimisation loop backpropagates ``loss`` and reports ``timesteps``."""
        return self.step(images, generators)

    def step(self, images: torch.Tensor, generators: Generators) -> SDSOutput:
        """Encode ``images`` and evaluate SDS on their latents; ``generators``: one per image.

        Shape:
            images: (B, 3, H, W) RGB in [0, 1], H and W multiples of 8 (512 for SD-1.5).
        """
        return self.step_latents(self.encode(images, generators), generators)

    def encode(self, images: torch.Tensor, generators: Generators) -> torch.Tensor:
        """z = latent_scale * (one sample of the VAE posterior of 2x - 1), differentiable in ``images``.

        The posterior is sampled here rather than by diffusers so that its noise is fp32 and drawn from
        each image's generator, like every other draw.

        Shape:
            images: (B, 3, H, W) in [0, 1]; returns (B, 4, H/8, W/8), fp32 (fp64 for an fp64 VAE).
        """
        if images.dim() != 4 or images.shape[1] != 3 or images.shape[2] % 8 or images.shape[3] % 8:
            raise ValueError(f"images must have shape (B, 3, H, W) with H, W multiples of 8, got {tuple(images.shape)}")
        generators = per_element(generators, images.shape[0])
        pixels = (2.0 * images - 1.0).to(self.device, self.vae_dtype)
        with self._autocast():
            moments = self.encoder(pixels)
            if self.quant_conv is not None:
                moments = self.quant_conv(moments)
        # fp16/bf16 moments are widened to fp32; fp64 stays fp64 (gradcheck)
        mean, logvar = moments.to(torch.promote_types(moments.dtype, torch.float32)).chunk(2, dim=1)
        # diffusers clamps the log-variance to the same range before sampling
        std = torch.exp(0.5 * logvar.clamp(-30.0, 20.0))
        return self.latent_scale * (mean + std * _randn(mean.shape, generators, self.device))

    def step_latents(self, z: torch.Tensor, generators: Generators) -> SDSOutput:
        """SDS on given latents: draw t and eps, run the UNet with guidance, return the surrogate.

        Shape:
            z: (B, C, h, w) latents (fp32, usually from :meth:`encode`).
        """
        batch = z.shape[0]
        config = self.config
        generators = per_element(generators, batch)
        timesteps = torch.cat([torch.randint(config.t_min, config.t_max + 1, (1,), generator=g, device=g.device)
                               for g in generators]).to(self.device)
        eps = _randn(z.shape, generators, self.device)
        abar = self.alphas_cumprod[timesteps].view(batch, 1, 1, 1)
        with torch.no_grad():
            z_t = abar.sqrt() * z.detach().float() + (1.0 - abar).sqrt() * eps
            eps_hat = self._guided_noise(z_t, timesteps)
            residual = sds_weight(abar, config.weighting) * (eps_hat - eps)
        loss = (residual * z).sum(dim=1).mean()
        return SDSOutput(loss=loss, timesteps=timesteps, grad_norm=residual.flatten(1).norm(dim=1))

    def _guided_noise(self, z_t: torch.Tensor, timesteps: torch.Tensor) -> torch.Tensor:
        """eps_hat = eps_u + s (eps_c - eps_u) from one UNet call on the 2B batch, combined in fp32."""
        batch = z_t.shape[0]
        context = torch.cat([self.uncond.expand(batch, -1, -1), self.cond.expand(batch, -1, -1)])
        try:
            with self._autocast():
                prediction = self.unet(
                    torch.cat([z_t, z_t]).to(self.unet_dtype),
                    torch.cat([timesteps, timesteps]),
                    encoder_hidden_states=context,
                ).sample
        except torch.OutOfMemoryError:
            raise
        except RuntimeError as error:  # a unet/config.json that loads but cannot run (padding 10**15)
            reason = (str(error).strip().splitlines() or [type(error).__name__])[0][:200]
            raise ModelError(f"The model's UNet fails on its first input ({reason}); its unet/config.json does not "
                             "fit a Stable Diffusion UNet: replace the model folder with a complete copy.") from None
        eps_uncond, eps_cond = prediction.float().chunk(2)
        return eps_uncond + self.config.guidance_scale * (eps_cond - eps_uncond)

    def _autocast(self) -> contextlib.AbstractContextManager[None]:
        if self.autocast_dtype is None:
            return contextlib.nullcontext()
        return torch.autocast(device_type=self.device.type, dtype=self.autocast_dtype)


def _randn(shape: torch.Size, generators: list[torch.Generator], device: torch.device) -> torch.Tensor:
    """Standard normal fp32 noise, element ``b`` of the batch drawn from ``generators[b]`` on its device, then
    moved to ``device``.

    Shape:
        shape (B, ...) -> (B, ...)
    """
    return torch.stack([torch.randn(shape[1:], generator=g, device=g.device, dtype=torch.float32)
                        for g in generators]).to(device)
