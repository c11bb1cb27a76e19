"""The two halves of wai-font, what each installs, and the install lines messages give.

wai-font is installed from a checkout of its repository (``pip install -e .``) until it is published on
PyPI as ``wai-font``; the lines below say both. ``pip install wai-font`` (today ``pip install -e .``) is
the *compile* half: reading and writing fonts, ``wai-font add`` and
``inspect``, and the ufo2ft feature writer and filter that fontmake runs (:mod:`wai_font.ufo2ft`). It
never imports torch, so a foundry's CI compiles fonts without the machine-learning stack.
``pip install "wai-font[generate]"`` (today ``pip install -e ".[generate]"``) adds the *generate* half that ``wai-font build`` runs once, on a
GPU if there is one: torch, Stable Diffusion (diffusers, transformers) and kornia's warps.
:func:`require_generate` is the one place that says so, before anything of it is imported.
"""

from __future__ import annotations

import importlib.util

from wai_font.errors import MissingExtraError

GENERATE_MODULES = ("torch", "diffusers", "transformers", "kornia", "safetensors")
"""The top-level modules of the ``generate`` extra that ``wai-font build`` imports."""
PUBLISHED_NAME = "wai-font"
"""The name the package will have on PyPI (``pip install wai-font`` does not work before that)."""
INSTALL_COMPILE = f"pip install -e . in a wai-font checkout (once published: pip install {PUBLISHED_NAME})"
"""How to install the compile half today: from the repository."""
INSTALL_GENERATE = (f'pip install -e ".[generate]" in a wai-font checkout (once published: '
                    f'pip install "{PUBLISHED_NAME}[generate]")')
"""How to install the generate half today."""
INSTALL_DASK = f'pip install -e ".[dask]" in a wai-font checkout (once published: pip install "{PUBLISHED_NAME}[dask]")'
INSTALL_CPU_TORCH = "pip install torch==2.13.0 --index-url https://download.pytorch.org/whl/cpu"
"""The CPU-only torch wheel (about 200 MB); PyPI's default Linux wheel is the CUDA build (several GB)."""


def missing_generate_modules() -> tuple[str, ...]:
    """Those of :data:`GENERATE_MODULES` that cannot be imported here (found without importing them)."""
    missing = []
    for name in GENERATE_MODULES:
        try:
            found = importlib.util.find_spec(name) is not None
        except (ImportError, ValueError):  # an import hook refusing it, a broken half-installed package
            found = False
        if not found:
            missing.append(name)
    return tuple(missing)


def require_generate(command: str) -> None:
    """Refuse ``command`` in one line when the generate extra is not installed.

    Raises:
        MissingExtraError: naming the missing modules and the install command.
    """
    missing = missing_generate_modules()
    if missing:
        raise MissingExtraError(
            f"`{command}` needs the generate extra, which is not installed (missing: {', '.join(missing)}); "
            f"install it with {INSTALL_GENERATE}; for a CPU-only torch run {INSTALL_CPU_TORCH} first."
        )
