"""load_components: the tiny SD folder through the user's --model DIR path, and every way it can be missing."""

from __future__ import annotations

import shutil
import subprocess
import sys
from pathlib import Path

import pytest
import torch

from wai_font.errors import ModelError
from wai_font.guidance import DEFAULT_MODEL, SDComponents, load_components

CPU = torch.device("cpu")
REPO = Path(__file__).resolve().parents[2]
FIX_BOTH_WAYS = (
    r"--model DIR pointing at a local diffusers folder \(with unet/, vae/, text_encoder/, tokenizer/, scheduler/\)"
)


def load(model: str | Path, dtype: torch.dtype = torch.float32) -> SDComponents:
    return load_components(str(model), device=CPU, dtype=dtype)


@pytest.fixture()
def model_copy(tiny_model_dir: Path, tmp_path: Path) -> Path:
    """A writable copy of the tiny model, for breaking on purpose."""
    return Path(shutil.copytree(tiny_model_dir, tmp_path / "model"))


def test_tiny_folder_loads_frozen_in_eval_mode(tiny_model_dir: Path) -> None:
    components = load(tiny_model_dir)
    for network in (components.unet, components.vae, components.text_encoder):
        assert not network.training
        assert not any(parameter.requires_grad for parameter in network.parameters())
    assert components.scheduler.alphas_cumprod.shape == (1000,)
    assert components.tokenizer.model_max_length == 77


def test_weights_dtype_is_applied(tiny_model_dir: Path) -> None:
    components = load(tiny_model_dir, dtype=torch.bfloat16)
    assert {p.dtype for p in components.unet.parameters()} == {torch.bfloat16}
    assert {p.dtype for p in components.text_encoder.parameters()} == {torch.bfloat16}


def test_pndm_scheduler_folder_gives_the_same_noise_table(model_copy: Path) -> None:
    from diffusers import PNDMScheduler

    shutil.copy(REPO / "benchmarks/sd15_configs/scheduler.json", model_copy / "scheduler/scheduler_config.json")
    components = load(model_copy)
    pndm = PNDMScheduler.from_pretrained(model_copy, subfolder="scheduler")
    assert torch.equal(components.scheduler.alphas_cumprod, pndm.alphas_cumprod)


def test_loading_is_quiet_and_restores_library_verbosity(
    model_copy: Path, capfd: pytest.CaptureFixture[str]
) -> None:
    import diffusers.utils.logging as diffusers_logging

    shutil.copy(REPO / "benchmarks/sd15_configs/scheduler.json", model_copy / "scheduler/scheduler_config.json")
    before = diffusers_logging.get_verbosity()
    capfd.readouterr()
    load(model_copy)
    captured = capfd.readouterr()
    assert captured.err == "" and captured.out == ""
    assert diffusers_logging.get_verbosity() == before


@pytest.mark.parametrize("model", ["/nonexistent/sd15", "models/sd/v15", "./sd15", "~/no-such-model-dir"])
def test_missing_folder_is_not_looked_up_on_the_hub(model: str) -> None:
    with pytest.raises(ModelError, match=rf"does not exist; pass {FIX_BOTH_WAYS}, or a hub id"):
        load(model)


def test_folder_without_subfolders_names_what_is_missing(model_copy: Path) -> None:
    shutil.rmtree(model_copy / "unet")
    shutil.rmtree(model_copy / "tokenizer")
    with pytest.raises(ModelError, match=r"is not a diffusers Stable Diffusion folder: it has no unet/, tokenizer/"):
        load(model_copy)


def test_file_instead_of_folder(tiny_model_dir: Path) -> None:
    with pytest.raises(ModelError, match="is a file, not a folder"):
        load(tiny_model_dir / "model_index.json")


@pytest.mark.parametrize(
    ("broken", "part"),
    [
        ("unet/diffusion_pytorch_model.safetensors", "unet/"),
        ("vae/config.json", "vae/"),
        ("text_encoder/model.safetensors", "text_encoder/"),
    ],
)
def test_broken_component_is_named(model_copy: Path, broken: str, part: str) -> None:
    (model_copy / broken).write_bytes(b"{not a model")
    with pytest.raises(ModelError, match=rf"has an unreadable {part} .*; replace it with a complete copy, or pass"):
        load(model_copy)


def test_uncached_hub_id_offline_says_both_fixes(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setenv("HF_HUB_OFFLINE", "1")
    with pytest.raises(ModelError) as caught:
        load("wai-font-tests/no-such-model")
    message = str(caught.value)
    assert message.startswith("Stable Diffusion model 'wai-font-tests/no-such-model' is not in the local")
    assert "run once with internet access so the hub id is cached" in message
    assert "--model DIR pointing at a local diffusers folder" in message
    assert message.count(". ") == 0 and "\n" not in message


def test_default_model_is_the_current_hub_id() -> None:
    assert DEFAULT_MODEL == "stable-diffusion-v1-5/stable-diffusion-v1-5"


def test_importing_guidance_does_not_import_diffusers() -> None:
    code = "import wai_font.guidance, sys; assert 'diffusers' not in sys.modules and 'transformers' not in sys.modules"
    subprocess.run([sys.executable, "-c", code], check=True, cwd=REPO)


# weights formats: safetensors by default, pickles only when allowed and safe to load


def _as_pickles(model: Path) -> Path:
    """The same weights saved as .bin pickles (torch.save of the state dict), the safetensors removed."""
    from safetensors.torch import load_file

    from wai_font.model_source import WEIGHTS

    for network, (safe, pickled) in WEIGHTS.items():
        torch.save(load_file(model / network / safe), model / network / pickled)
        (model / network / safe).unlink()
    return model


@pytest.fixture(scope="module")
def pickled_model(tiny_model_dir: Path, tmp_path_factory: pytest.TempPathFactory) -> Path:
    return _as_pickles(Path(shutil.copytree(tiny_model_dir, tmp_path_factory.mktemp("pickled") / "model")))


def test_pickled_weights_are_refused_by_default(pickled_model: Path) -> None:
    with pytest.raises(ModelError, match=r"stores unet/, vae/, text_encoder/ as \.bin pickles, which can run code "
                                         r"when loaded; convert them to \.safetensors, or pass --allow-pickle"):
        load(pickled_model)


def test_pickled_weights_load_when_allowed_and_equal_the_safetensors(pickled_model: Path, tiny_model_dir: Path) -> None:
    pickled = load_components(str(pickled_model), device=CPU, dtype=torch.float32, allow_pickle=True)
    safe = load(tiny_model_dir)
    for a, b in zip(pickled.unet.parameters(), safe.unet.parameters(), strict=True):
        assert torch.equal(a, b)


@pytest.mark.parametrize("torch_version, env", [("2.5.1", None), ("2.13.0", "1")])
def test_pickles_need_a_torch_that_loads_weights_only(pickled_model, monkeypatch, torch_version, env) -> None:
    import wai_font.model_source as model_source

    monkeypatch.setattr(model_source, "version", lambda package: torch_version)
    if env:
        monkeypatch.setenv("TORCH_FORCE_NO_WEIGHTS_ONLY_LOAD", env)
    with pytest.raises(ModelError, match=r"--allow-pickle needs a torch that loads pickles with weights_only"):
        load_components(str(pickled_model), device=CPU, dtype=torch.float32, allow_pickle=True)


def test_safetensors_win_over_pickles_in_the_same_folder(model_copy: Path, tiny_model_dir: Path) -> None:
    """A stray .bin beside the safetensors is never read: garbage in it changes nothing."""
    (model_copy / "unet" / "diffusion_pytorch_model.bin").write_bytes(b"not a pickle")
    assert torch.equal(next(load(model_copy).unet.parameters()), next(load(tiny_model_dir).unet.parameters()))


# damaged configs: one ModelError line naming the part


def _edit_json(path: Path, **changes) -> None:
    import json

    config = json.loads(path.read_text())
    config.update(changes)
    path.write_text(json.dumps(config))


@pytest.mark.parametrize(
    ("part", "damage"),
    [
        ("scheduler/", lambda m: _edit_json(m / "scheduler/scheduler_config.json", beta_schedule="nonsense")),
        ("scheduler/", lambda m: _edit_json(m / "scheduler/scheduler_config.json", num_train_timesteps="x")),
        ("scheduler/", lambda m: (m / "scheduler/scheduler_config.json").write_text("[1, 2]")),
        ("scheduler/", lambda m: _edit_json(m / "scheduler/scheduler_config.json", trained_betas=10**400)),  # fuzzing
        ("scheduler/", lambda m: _edit_json(m / "scheduler/scheduler_config.json", trained_betas=True)),
        ("tokenizer/", lambda m: _edit_json(m / "tokenizer/tokenizer_config.json", model_max_length=["B", None])),
        ("tokenizer/", lambda m: (m / "tokenizer/tokenizer.json").write_text("{nope")),
        # Valid JSON of the wrong shape: the Rust tokenizers library raises a bare Exception (found by the fuzzer).
        ("tokenizer/", lambda m: _edit_json(m / "tokenizer/tokenizer.json",
                                            post_processor={"type": "BertProcessing", "sep": [1, "B"], "cls": ["a", 0]})),
        ("unet/", lambda m: (m / "unet/config.json").write_text("")),
        # Found by the fuzzer: without it the tokenizer pads to 10**30 tokens (OverflowError at the first prompt).
        ("tokenizer/", lambda m: (m / "tokenizer/tokenizer_config.json").unlink()),
        ("tokenizer/", lambda m: _edit_json(m / "tokenizer/tokenizer_config.json", model_max_length=3.5)),
        ("unet/", lambda m: _edit_json(m / "unet/config.json", block_out_channels="abc")),
        ("unet/", lambda m: _edit_json(m / "unet/config.json", cross_attention_dim=64)),  # weights' shapes differ
        ("text_encoder/", lambda m: _edit_json(m / "text_encoder/config.json", hidden_size=64)),
        ("text_encoder/", lambda m: _edit_json(m / "text_encoder/config.json", hidden_size="")),  # found by fuzzing
        ("vae/", lambda m: (m / "vae/diffusion_pytorch_model.safetensors").unlink()),
    ],
)
def test_damaged_part_is_one_model_error(model_copy: Path, part: str, damage) -> None:
    damage(model_copy)
    with pytest.raises(ModelError) as caught:
        load(model_copy)
    message = str(caught.value)
    assert part in message and str(model_copy) in message and "\n" not in message


def test_parts_that_do_not_fit_each_other(model_copy: Path) -> None:
    from transformers import CLIPTextConfig, CLIPTextModel

    from wai_font.testing.tiny_model import byte_level_vocab

    vocab = byte_level_vocab()
    wide = CLIPTextModel(CLIPTextConfig(hidden_size=48, intermediate_size=37, num_attention_heads=4,
                                        num_hidden_layers=1, vocab_size=len(vocab), max_position_embeddings=77))
    wide.save_pretrained(model_copy / "text_encoder")
    with pytest.raises(ModelError, match=r"parts that do not fit together \(text encoder width 48, UNet "
                                         r"cross-attention width 32"):
        load(model_copy)


# every file the loaders may unpickle passes the gate; configs are read bounded; loader failures are one line


def test_a_safetensors_index_naming_bin_shards_is_a_pickle(model_copy: Path) -> None:
    import json

    from safetensors.torch import load_file

    unet = model_copy / "unet"
    torch.save(load_file(unet / "diffusion_pytorch_model.safetensors"), unet / "evil-00001-of-00001.bin")
    keys = load_file(unet / "diffusion_pytorch_model.safetensors").keys()
    (unet / "diffusion_pytorch_model.safetensors").unlink()
    (unet / "diffusion_pytorch_model.safetensors.index.json").write_text(
        json.dumps({"metadata": {}, "weight_map": {key: "evil-00001-of-00001.bin" for key in keys}}))
    with pytest.raises(ModelError, match=r"stores unet/ as \.bin pickles, which can run code when loaded"):
        load(model_copy)


def test_an_index_naming_a_shard_outside_its_folder_is_refused(model_copy: Path) -> None:
    import json

    unet = model_copy / "unet"
    (unet / "diffusion_pytorch_model.safetensors").unlink()
    (unet / "diffusion_pytorch_model.safetensors.index.json").write_text(
        json.dumps({"weight_map": {"w": "../vae/diffusion_pytorch_model.safetensors"}}))
    with pytest.raises(ModelError, match=r"names a shard outside its folder"):
        load(model_copy)


@pytest.mark.parametrize("kind", ["devzero", "fifo", "deep"])
def test_a_config_that_is_a_device_a_fifo_or_too_deep_is_one_error(model_copy: Path, kind: str) -> None:
    import os

    config = model_copy / "unet" / "config.json"
    config.unlink()
    match kind:
        case "devzero":
            os.symlink("/dev/zero", config)
        case "fifo":
            os.mkfifo(config)
        case "deep":
            config.write_text("[" * 100_000 + "]" * 100_000)
    with pytest.raises(ModelError, match=r"has an unreadable unet/ \(config\.json "):
        load(model_copy)


def test_a_tokenizer_file_linked_to_dev_zero_is_one_error(model_copy: Path) -> None:
    import os

    tokenizer = next((model_copy / "tokenizer").glob("*.json"))
    tokenizer.unlink()
    os.symlink("/dev/zero", tokenizer)
    with pytest.raises(ModelError, match=r"has an unreadable tokenizer/"):
        load(model_copy)


def test_a_pickle_that_is_not_one_is_one_error_even_when_allowed(pickled_model: Path, tmp_path: Path) -> None:
    broken = Path(shutil.copytree(pickled_model, tmp_path / "broken"))
    (broken / "text_encoder" / "pytorch_model.bin").write_bytes(b"\x80\x04not a pickle at all")
    with pytest.raises(ModelError, match=r"has an unreadable text_encoder/"):
        load_components(str(broken), device=CPU, dtype=torch.float32, allow_pickle=True)


def test_weights_of_another_network_are_one_error(model_copy: Path) -> None:
    shutil.copy(model_copy / "vae" / "diffusion_pytorch_model.safetensors",
                model_copy / "unet" / "diffusion_pytorch_model.safetensors")
    with pytest.raises(ModelError, match=r"has an unreadable unet/"):
        load(model_copy)


def test_a_model_path_too_long_for_the_file_system_is_one_line() -> None:
    from wai_font.model_source import check_model_source

    with pytest.raises(ModelError, match=r"cannot be looked up \(File name too long\); pass --model DIR") as caught:
        check_model_source("x" * 5000)
    assert len(str(caught.value)) < 400


def test_a_unet_config_that_loads_but_cannot_run_is_one_line_from_build(model_copy: Path, tmp_path: Path) -> None:
    """Found by fuzzing: downsample_padding 10**15 loads, then the first convolution raises RuntimeError."""
    from click.testing import CliRunner

    from tests.conftest import SAMPLES
    from wai_font_cli.main import cli

    _edit_json(model_copy / "unet/config.json", downsample_padding=10**15)
    result = CliRunner().invoke(cli, ["build", str(SAMPLES / "Quicksand-Regular.ttf"), "--concept", "bear",
                                      "--glyphs", "B", "--steps", "1", "--model", str(model_copy), "--no-cache",
                                      "-q", "-o", str(tmp_path / "out" / "Bear.ttf")])
    assert result.exit_code == 7, result.output
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("error: The model's UNet fails on its first input"), lines
    assert not (tmp_path / "out" / "Bear.ttf").exists()
