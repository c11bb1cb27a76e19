"""`wai-font build` as a new user meets it: every mistake one line before torch loads, the loading line,
no library chatter, Ctrl-C at start-up, --face, a proof that shows every optimised glyph, and a failed
final write that keeps the optimised outlines."""

from __future__ import annotations

import json
import subprocess
import sys
import textwrap
from pathlib import Path

import numpy as np
import pytest
from click.testing import CliRunner
from PIL import Image

from wai_font.proof import proof_image
from wai_font_cli.main import cli

from tests.cli import write_outline_svg

REPO = Path(__file__).resolve().parents[2]


def build_args(font: Path, out: Path, model: Path | str, *extra: str) -> list[str]:
    return ["build", str(font), "--concept", "bear", "--glyphs", "B", "--steps", "1", "--model", str(model),
            "-o", str(out), "--quiet", *extra]


def invoke(*args: str):
    return CliRunner().invoke(cli, list(args), catch_exceptions=False)


def one_error_line(result, *words: str) -> str:
    lines = result.output.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("error: "), result.output
    assert all(word in lines[0] for word in words), lines[0]
    return lines[0]


# mistakes before torch: a subprocess in which importing torch, diffusers or transformers is an error


BLOCKER = textwrap.dedent("""
    import sys
    BLOCKED = {"torch", "diffusers", "transformers"}
    class Block:
        def find_spec(self, name, path=None, target=None):
            if name.split(".")[0] in BLOCKED:
                raise {raise_}
            return None
    sys.meta_path.insert(0, Block())
    sys.argv = ["wai-font", *sys.argv[1:]]
    from wai_font_cli.main import main
    main()
""")


def run_blocked(*args: str, raise_: str = "ImportError('torch was imported before the checks')"):
    code = BLOCKER.replace("{raise_}", raise_)
    return subprocess.run([sys.executable, "-c", code, *args], capture_output=True, text=True, cwd=REPO,
                          timeout=60, env={"HF_HUB_OFFLINE": "1", "PATH": "/usr/bin:/bin"})


@pytest.fixture(scope="module")
def font_with_b_bear(quicksand: Path, tmp_path_factory: pytest.TempPathFactory) -> Path:
    """Quicksand that already has B.bear (a first `wai-font add`): a second bear B cannot be named so."""
    folder = tmp_path_factory.mktemp("added")
    svg = write_outline_svg(quicksand, "B", folder / "B.svg")
    out = folder / "QuicksandBear-Regular.ttf"
    assert invoke("add", str(quicksand), "--glyph", "B", "--concept", "bear", "--outline", str(svg),
                  "-o", str(out)).exit_code == 0
    return out


def test_every_mistake_is_one_line_before_torch_loads(quicksand, tiny_model_dir, font_with_b_bear, tmp_path):
    pickled = tmp_path / "pickled"
    for sub in ("unet", "vae", "text_encoder", "tokenizer", "scheduler"):
        (pickled / sub).mkdir(parents=True)
    for sub in ("unet", "vae", "text_encoder"):
        (pickled / sub / "config.json").write_text("{}")
    (pickled / "scheduler/scheduler_config.json").write_text("{}")
    for sub in ("unet", "vae"):
        (pickled / sub / "diffusion_pytorch_model.bin").write_bytes(b"pickle")
    (pickled / "text_encoder/pytorch_model.bin").write_bytes(b"pickle")
    broken = tmp_path / "broken"
    broken.mkdir()
    for path in tiny_model_dir.rglob("*"):
        target = broken / path.relative_to(tiny_model_dir)
        if path.is_dir():
            target.mkdir(exist_ok=True)
        else:
            target.symlink_to(path)
    (broken / "scheduler/scheduler_config.json").unlink()
    (broken / "scheduler/scheduler_config.json").write_text("{\"beta_start\": ")
    existing = tmp_path / "QB-Regular.ttf"
    existing.write_bytes(b"keep me")
    out = tmp_path / "new" / "QB-Regular.ttf"
    cases = [
        (build_args(quicksand, out, tiny_model_dir, "--glyphs", "Ж"), 4, ["Ж"]),
        (build_args(quicksand, out, tmp_path / "no-such-model"), 7, ["no-such-model", "--model"]),
        (build_args(quicksand, out, "not a hub id/x y"), 7, ["does not exist"]),
        (build_args(quicksand, out, pickled), 7, ["--allow-pickle", ".bin pickles"]),
        (build_args(quicksand, out, broken), 7, ["scheduler/", "not valid JSON"]),
        (build_args(quicksand, existing, tiny_model_dir), 6, ["--force"]),
        (build_args(quicksand, tmp_path / "QB-Regular.otf", tiny_model_dir), 6, [".ttf"]),
        (build_args(quicksand, out, tiny_model_dir, "--resume"), 6, ["--checkpoint-every"]),
        (build_args(font_with_b_bear, out, tiny_model_dir), 4, ["B.bear"]),  # the writer's dry run
        (build_args(quicksand, out, tiny_model_dir, "--face", "1"), 3, ["--face"]),
    ]
    for args, code, words in cases:
        result = run_blocked(*args)
        lines = result.stderr.strip().splitlines()
        assert result.returncode == code, (args, result.stderr)
        assert len(lines) == 1 and lines[0].startswith("error: "), result.stderr
        assert all(word in lines[0] for word in words), lines[0]
    assert existing.read_bytes() == b"keep me"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["QB-Regular.ttf", "broken", "pickled"]  # no new/ left


def test_ctrl_c_while_torch_imports_is_one_line_and_130(quicksand, tiny_model_dir, tmp_path):
    result = run_blocked(*build_args(quicksand, tmp_path / "QB-Regular.ttf", tiny_model_dir),
                         raise_="KeyboardInterrupt")
    assert result.returncode == 130
    assert result.stderr.strip().splitlines() == ["error: interrupted; no font was written"]
    assert list(tmp_path.iterdir()) == []


def test_ctrl_c_while_the_model_loads_is_one_line_and_130(quicksand, tiny_model_dir, tmp_path, monkeypatch):
    import wai_font.guidance.model as model

    def interrupted(*args, **kwargs):
        raise KeyboardInterrupt

    monkeypatch.setattr(model, "_load", interrupted)
    result = CliRunner().invoke(cli, build_args(quicksand, tmp_path / "QB-Regular.ttf", tiny_model_dir))
    assert result.exit_code == 130
    assert result.output.strip().splitlines() == ["error: interrupted; no font was written"]
    assert list(tmp_path.iterdir()) == []


# what a build shows


def test_loading_line_and_no_library_chatter(quicksand, tiny_model_dir, tmp_path, capfd):
    args = [a for a in build_args(quicksand, tmp_path / "QB-Regular.ttf", tiny_model_dir) if a != "--quiet"]
    capfd.readouterr()
    result = CliRunner().invoke(cli, args, catch_exceptions=False)
    assert result.exit_code == 0, result.output
    leaked = capfd.readouterr()
    assert leaked.err == "" and leaked.out == ""  # nothing past click's streams: no hub, diffusers, fontTools lines
    stderr = result.stderr
    assert stderr.count(f"info: loading the model {tiny_model_dir}") == 1
    assert "step 1/1" in stderr
    assert all(line.startswith(("info: ", "step ", "warning: ")) for line in stderr.splitlines() if line.strip())


def test_verbose_works_after_the_command_too(quicksand, tmp_path):
    import logging

    before = invoke("-v", "inspect", str(quicksand))
    assert logging.getLogger("wai_font").level == logging.INFO
    after = invoke("inspect", str(quicksand), "-v")
    assert logging.getLogger("wai_font").level == logging.INFO
    assert before.exit_code == after.exit_code == 0 and before.output == after.output
    invoke("inspect", str(quicksand))
    assert logging.getLogger("wai_font").level == logging.NOTSET and logging.getLogger().level == logging.WARNING
    result = CliRunner().invoke(cli, build_args(quicksand, tmp_path / "o.ttf", tmp_path / "none") + ["-vv"])
    assert result.exit_code == 7 and logging.getLogger().level == logging.DEBUG
    invoke("inspect", str(quicksand))


def test_offline_hub_retries_stay_off_the_terminal(quicksand, tmp_path, monkeypatch, capfd):
    """A hub that answers 503: huggingface_hub retries five times, logging each; the user sees one line."""
    import http.server
    import threading

    import huggingface_hub.constants as constants
    import huggingface_hub.utils._http as hub_http

    class Unavailable(http.server.BaseHTTPRequestHandler):
        """The hub's API answers (a repo with model_index.json), its file downloads are 503."""

        def do_GET(self):
            if "/tree/" in self.path:
                answer = [{"type": "file", "path": "model_index.json", "size": 10, "oid": "1" * 40}]
            elif self.path.startswith("/api/models/"):
                answer = {"id": "wai-font-tests/sd", "sha": "0" * 40, "siblings": [{"rfilename": "model_index.json"}]}
            else:
                self.send_response(503)
                self.end_headers()
                return
            body = json.dumps(answer).encode()
            self.send_response(200)
            self.send_header("Content-Type", "application/json")
            self.send_header("Content-Length", str(len(body)))
            self.end_headers()
            self.wfile.write(body)

        do_HEAD = do_GET

        def log_message(self, *args):
            requests.append(args)

    requests: list = []
    server = http.server.ThreadingHTTPServer(("127.0.0.1", 0), Unavailable)
    threading.Thread(target=server.serve_forever, daemon=True).start()
    monkeypatch.setattr(constants, "HF_HUB_OFFLINE", False)
    endpoint = f"http://127.0.0.1:{server.server_port}"
    monkeypatch.setattr(constants, "ENDPOINT", endpoint)
    monkeypatch.setattr(constants, "HUGGINGFACE_CO_URL_TEMPLATE", endpoint + "/{repo_id}/resolve/{revision}/{filename}")
    monkeypatch.setattr(constants, "HF_HUB_CACHE", str(tmp_path / "cache"))
    monkeypatch.setattr(hub_http.time, "sleep", lambda seconds: None)
    capfd.readouterr()
    try:
        result = CliRunner().invoke(cli, build_args(quicksand, tmp_path / "QB-Regular.ttf", "wai-font-tests/sd"))
    finally:
        server.shutdown()
    assert result.exit_code == 7
    one_error_line(result, "'wai-font-tests/sd' is not in the local Hugging Face cache")
    assert capfd.readouterr().err == ""
    assert sum("HEAD /wai-font-tests/sd/resolve/" in str(r) for r in requests) >= 6, requests  # the hub retried


def test_proof_shows_every_optimised_glyph(quicksand, tiny_model_dir, tmp_path):
    """B and e of "bear": the proof sets "Bear" (the old one set "bear", without the optimised B)."""
    from wai_font.evaluate import GlyphScore, score_caption

    out = tmp_path / "QB-Regular.ttf"
    result = invoke(*build_args(quicksand, out, tiny_model_dir, "--glyphs", "B,e,z"))
    assert result.exit_code == 0, result.output
    report = json.loads((tmp_path / "QB-Regular.report.json").read_text())
    tag = report["output"]["feature_tag"]
    # Under the caption, the classifier's scores of each alternate, in --glyphs order.
    notes = [score_caption(GlyphScore(glyph=report["glyphs"][g]["alternate"], letter=g, **report["glyphs"][g]["scores"]))
             for g in "Bez"]
    png = Image.open(tmp_path / "QB-Regular.proof.png")
    assert png.mode == "L"
    assert np.array_equal(np.asarray(png), np.asarray(proof_image(out, "Bear z", {tag: True}, label="bear", notes=notes)))


@pytest.mark.parametrize("chars, concept, text", [
    ("B", "bear", "Bear"), ("Be", "bear", "Bear"), ("b", "bear", "bear"), ("Bb", "bob", "boB"),
    ("BO", "bob", "BOb"), ("BX", "bear", "Bear X"), ("XY", "bear", "X Y"), ("AE", "TEA", "TEA"),
])
def test_proof_text_places_each_character_once(chars, concept, text):
    from wai_font.pipeline.finish import proof_text
    from wai_font.fontio import CubicGlyph

    glyphs = [CubicGlyph(name=c, unicode=ord(c), advance=500, contours=()) for c in chars]
    glyphs.append(CubicGlyph(name="a.sc", unicode=None, advance=500, contours=()))
    assert proof_text(concept, glyphs) == (text, ("a.sc",))


# --face and a final write that fails


def test_face_of_a_collection(quicksand, tiny_model_dir, tmp_path):
    from fontTools.ttLib import TTCollection, TTFont

    second = TTFont(quicksand)
    for record in second["name"].names:
        if record.nameID in (1, 4, 16):
            record.string = "Sandquick"
    collection = TTCollection()
    collection.fonts = [TTFont(quicksand), second]
    ttc = tmp_path / "Pair.ttc"
    collection.save(ttc)
    out = tmp_path / "Pair1.ttf"
    one_error_line(invoke(*build_args(ttc, out, tiny_model_dir)), "--face")
    result = invoke(*build_args(ttc, out, tiny_model_dir, "--face", "1"))
    assert result.exit_code == 0, result.output
    assert TTFont(out)["name"].getDebugName(1).startswith("Sandquick")


def test_a_failed_final_write_keeps_the_optimised_outlines(quicksand, tiny_model_dir, tmp_path, monkeypatch):
    import wai_font.pipeline.finish as finish_module
    from wai_font.errors import OutputError

    real_write = finish_module.write_alternates

    def full_disk(*args, dry_run=False, **kwargs):
        if not dry_run:
            raise OutputError(f"Cannot write {args[3]}: No space left on device; choose another output path.")
        return real_write(*args, dry_run=dry_run, **kwargs)

    monkeypatch.setattr(finish_module, "write_alternates", full_disk)
    out = tmp_path / "QB-Regular.ttf"
    result = CliRunner().invoke(cli, build_args(quicksand, out, tiny_model_dir))
    svg = tmp_path / "QB-Regular.B.bear.svg"
    assert result.exit_code == 6
    one_error_line(result, "No space left on device", f"the optimised outlines are kept in {svg}", "wai-font add")
    assert sorted(p.name for p in tmp_path.iterdir()) == [svg.name]
    monkeypatch.setattr(finish_module, "write_alternates", real_write)
    added = invoke("add", str(quicksand), "--glyph", "B", "--concept", "bear", "--outline", str(svg), "-o", str(out))
    assert added.exit_code == 0, added.output


def test_a_build_failing_at_its_proof_writes_no_font_and_keeps_the_outlines(quicksand, tiny_model_dir, tmp_path,
                                                                             monkeypatch):
    import wai_font.pipeline.finish as finish_module
    from wai_font.errors import OutputError

    def full_disk(image, path):
        raise OutputError(f"Cannot write {path}: No space left on device; choose another output path.")

    monkeypatch.setattr(finish_module, "save_png", full_disk)
    stale = tmp_path / ".wai-font-stage.999999999.abcdefgh"  # left by a build killed with SIGKILL
    (stale / "QB-Regular.ttf").mkdir(parents=True)
    out = tmp_path / "QB-Regular.ttf"
    result = CliRunner().invoke(cli, build_args(quicksand, out, tiny_model_dir))
    svg = tmp_path / "QB-Regular.B.bear.svg"
    assert result.exit_code == 6
    one_error_line(result, "No space left on device", "nothing else was written",
                   f"the optimised outlines are kept in {svg}")
    assert sorted(p.name for p in tmp_path.iterdir()) == [svg.name]
