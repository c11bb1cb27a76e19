"""``python -m wai_font``: the ``wai-font`` command line (:mod:`wai_font_cli.main`), for environments
where the console script is not on PATH."""

from wai_font_cli import run

if __name__ == "__main__":
    run()
