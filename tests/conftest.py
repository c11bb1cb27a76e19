"""Shared fixtures: the sample fonts, an offline hub, and the --runslow switch."""

from __future__ import annotations

import os
from collections.abc import Iterator
from pathlib import Path

import pytest

os.environ.setdefault("HF_HUB_OFFLINE", "1")
# As the command line does (cli/__init__.py): OpenMP threads that spin stall a loaded 2-core machine.
os.environ.setdefault("OMP_WAIT_POLICY", "PASSIVE")
os.environ.setdefault("SOURCE_DATE_EPOCH", "1700000000")

SAMPLES = Path(__file__).resolve().parents[1] / "sample_fonts"


def pytest_addoption(parser: pytest.Parser) -> None:
    parser.addoption("--runslow", action="store_true", help="run tests marked slow (full-size models)")


def pytest_collection_modifyitems(config: pytest.Config, items: list[pytest.Item]) -> None:
    if config.getoption("--runslow"):
        return
    skip = pytest.mark.skip(reason="slow: pass --runslow to run")
    for item in items:
        if "slow" in item.keywords:
            item.add_marker(skip)


@pytest.fixture(scope="session", autouse=True)
def _no_user_glyph_cache(tmp_path_factory: pytest.TempPathFactory) -> Iterator[None]:
    """Fixtures wider than one test (a module's interrupted build) get a cache of the session's, never the
    user's own: a user's earlier build of the same glyph would be a cache hit there and change the test."""
    with pytest.MonkeyPatch.context() as patch:
        patch.setenv("WAI_FONT_CACHE", str(tmp_path_factory.mktemp("session_glyph_cache")))
        yield


@pytest.fixture(autouse=True)
def _own_glyph_cache(tmp_path_factory: pytest.TempPathFactory, monkeypatch: pytest.MonkeyPatch) -> None:
    """Each test its own glyph cache (``wai-font build`` uses one by default): no hits from other tests."""
    monkeypatch.setenv("WAI_FONT_CACHE", str(tmp_path_factory.mktemp("glyph_cache")))


@pytest.fixture(scope="session")
def quicksand() -> Path:
    """Static TTF with GSUB (frac, liga, locl), class kerning and marks: the paper's own font."""
    return SAMPLES / "Quicksand-Regular.ttf"


@pytest.fixture(scope="session")
def cantarell() -> Path:
    """CFF-flavoured OTF whose ss01 and salt are already taken; post format 3."""
    return SAMPLES / "Cantarell-Regular.otf"


@pytest.fixture(scope="session")
def inter_vf() -> Path:
    """Variable TTF (wght 100-900) with gvar and HVAR, subset to ASCII."""
    return SAMPLES / "InterSubset-Roman.var.ttf"


@pytest.fixture(scope="session")
def sample_ufo() -> Path:
    """UFO source (made from Quicksand by sample_fonts/make_sample_ufo.py) that compiles with ufo2ft."""
    return SAMPLES / "QuicksandSample-Regular.ufo"


@pytest.fixture(scope="session")
def tiny_model_dir(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """A tiny random Stable Diffusion saved as a diffusers folder, loaded like a user's ``--model DIR``."""
    from wai_font.testing.tiny_model import save_tiny_sd

    return save_tiny_sd(tmp_path_factory.mktemp("tiny_sd"))


def system_font(path: str) -> Path:
    """A font installed from a Debian package (``.ci/run`` installs them); skipped here when it is absent.

    CI sets ``WAI_FONT_SYSTEM_FONTS=require``, so there a missing font fails the test instead of
    skipping it: a regression test on a real font must never pass by not running.
    """
    font = Path(path)
    if not font.exists():
        if os.environ.get("WAI_FONT_SYSTEM_FONTS") == "require":
            pytest.fail(f"{path} is missing: install its Debian package (see .ci/run)")
        pytest.skip(f"{path} is not installed (a Debian font package, see .ci/run)")
    return font
