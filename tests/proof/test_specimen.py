"""The HTML specimen (wai_font.proof.specimen): self-contained page, drawn by headless Chromium.

In a screenshot the default cell and the stylistic-set cell of the word row must differ where the
alternate's letter is and be pixel-identical everywhere else; a font Chromium rejects falls back to a
system font in both cells, which gives no difference, so a broken page or font fails. For the sample
variable font the page's slider location (``#wght=100`` / ``#wght=900`` in the address) must change the
ink of the letters.
"""

from __future__ import annotations

import base64
import html
import json
import os
import re
import shutil
import subprocess
from pathlib import Path

import numpy as np
import pytest
from click.testing import CliRunner
from fontTools.ttLib import TTFont
from PIL import Image

from tests.cli import write_outline_svg
from wai_font.errors import ConfigError
from wai_font.proof.specimen import CELL_PX, PAD_PX, WORD_SIZES, sample_pangram, sample_word, specimen_html
from wai_font_cli.main import cli

CHROMIUM = shutil.which("chromium") or "/usr/bin/chromium"
needs_chromium = pytest.mark.skipif(not Path(CHROMIUM).exists(),
                                    reason="Debian chromium is not installed (apt-get install chromium)")
BODY_MARGIN_PX = 24  # the page's body margin: the left cell starts here, the right cell CELL_PX later
DARK = 96  # samples are black; labels and headings are gray (#777, #999), never this dark


def add_bear(font: Path, out: Path, tmp_path: Path, *extra: str) -> Path:
    svg = write_outline_svg(font, "B", tmp_path / f"{out.stem}.B.svg", amplitude=0.06)
    result = CliRunner().invoke(cli, ["add", str(font), "--glyph", "B", "--concept", "bear", "--outline", str(svg),
                                      "-o", str(out), "--specimen", *extra])
    assert result.exit_code == 0, result.output
    return out


@pytest.fixture(scope="module")
def quicksand_bear(quicksand: Path, tmp_path_factory: pytest.TempPathFactory) -> Path:
    folder = tmp_path_factory.mktemp("specimen")
    return add_bear(quicksand, folder / "QuicksandBear-Regular.ttf", folder)


@pytest.fixture(scope="module")
def inter_bear(tmp_path_factory: pytest.TempPathFactory) -> Path:
    folder = tmp_path_factory.mktemp("specimen_vf")
    source = Path(__file__).resolve().parents[2] / "sample_fonts" / "InterSubset-Roman.var.ttf"
    # Drawn at the default and at the Black master: the alternate varies along wght (issue 7).
    black = write_outline_svg(source, "B", folder / "B.black.svg", amplitude=0.06, master=(("wght", 1.0),))
    return add_bear(source, folder / "InterBear.ttf", folder, "--outline-master", f"wght=900={black}")


def screenshot(page: Path, tmp_path: Path, fragment: str = "", name: str = "shot.png") -> np.ndarray:
    shot = tmp_path / name
    subprocess.run([CHROMIUM, "--headless", "--no-sandbox", "--disable-gpu", "--disable-background-networking",
                    "--disable-component-update", "--no-first-run", f"--user-data-dir={tmp_path / 'profile'}",
                    "--hide-scrollbars", "--force-device-scale-factor=1", "--window-size=1500,900",
                    "--virtual-time-budget=3000", f"--screenshot={shot}", page.as_uri() + fragment],
                   capture_output=True, timeout=120, check=False, env={**os.environ, "HOME": str(tmp_path)})
    assert shot.exists(), "chromium wrote no screenshot"
    return np.asarray(Image.open(shot).convert("L"), dtype=np.int16)


def cells(pixels: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    left = pixels[:, BODY_MARGIN_PX : BODY_MARGIN_PX + CELL_PX]
    right = pixels[:, BODY_MARGIN_PX + CELL_PX : BODY_MARGIN_PX + 2 * CELL_PX]
    return left, right


def bands(dark: np.ndarray) -> list[slice]:
    """Runs of pixel rows holding dark (sample) ink, top to bottom."""
    rows = np.flatnonzero(dark.any(axis=1))
    breaks = np.flatnonzero(np.diff(rows) > 1)
    starts, stops = np.r_[rows[0], rows[breaks + 1]], np.r_[rows[breaks], rows[-1]] + 1
    return [slice(int(a), int(b)) for a, b in zip(starts, stops)]


def b_end_px(font: Path, size: int) -> float:
    ttfont = TTFont(font)
    base = ttfont.getBestCmap()[ord("B")]
    return PAD_PX + ttfont["hmtx"][base][0] * size / ttfont["head"].unitsPerEm


_MEASURE = """
document.fonts.ready.then(() => {
  const root = document.documentElement;
  const found = {window: root.clientWidth, page: root.scrollWidth, samples: []};
  for (const sample of document.querySelectorAll(".sample")) {
    const cell = sample.parentElement.getBoundingClientRect();
    const range = document.createRange();
    range.selectNodeContents(sample);
    const text = range.getBoundingClientRect();
    found.samples.push({size: parseFloat(sample.style.fontSize), text: sample.textContent,
                        cell: [cell.left, cell.right], ink: [text.left, text.right], height: text.height,
                        end: sample.closest(".row").dataset.axisEnd || null,
                        variations: getComputedStyle(sample).fontVariationSettings});
  }
  const out = document.createElement("pre");
  out.id = "wai-measured";
  out.textContent = JSON.stringify(found);
  document.body.appendChild(out);
});
"""


def layout(page: Path, tmp_path: Path, width: int, fragment: str = "") -> dict:
    """Element boxes of the page in Chromium at a ``width`` px window: the page, every sample's cell and text."""
    measured = tmp_path / f"measured-{width}.html"
    measured.write_text(page.read_text(encoding="utf-8").replace("</body>", f"<script>{_MEASURE}</script></body>"),
                        encoding="utf-8")
    done = subprocess.run([CHROMIUM, "--headless", "--no-sandbox", "--disable-gpu", "--disable-background-networking",
                           "--disable-component-update", "--no-first-run", f"--user-data-dir={tmp_path / 'profile'}",
                           "--hide-scrollbars", "--force-device-scale-factor=1", f"--window-size={width},900",
                           "--virtual-time-budget=3000", "--dump-dom", measured.as_uri() + fragment],
                          capture_output=True, text=True, timeout=120, check=False, env={**os.environ, "HOME": str(tmp_path)})
    found = re.search(r'<pre id="wai-measured">([^<]*)</pre>', done.stdout)
    assert found, f"chromium measured nothing: {done.stderr[-500:]}"
    return json.loads(html.unescape(found.group(1)))


# smoke


def test_page_embeds_the_font_and_needs_nothing_else(quicksand_bear: Path) -> None:
    page = quicksand_bear.with_name("QuicksandBear-Regular.specimen.html")
    text = page.read_text(encoding="utf-8")
    assert text == specimen_html(quicksand_bear, "bear")
    embedded = re.search(r'url\("data:font/ttf;base64,([A-Za-z0-9+/=]+)"\) format\("truetype"\)', text)
    assert embedded and base64.b64decode(embedded.group(1)) == quicksand_bear.read_bytes()
    assert not re.search(r"https?:|<link|<script src|@import", text)
    assert text.count('font-feature-settings: &quot;ss01&quot; 1') == len(WORD_SIZES) + 3
    assert 'type="range"' not in text  # a static font has no axes
    for size in WORD_SIZES:
        assert f"font-size: {size}px" in text


def test_variable_font_gets_a_slider_per_axis(inter_bear: Path) -> None:
    text = inter_bear.with_name("InterBear.specimen.html").read_text(encoding="utf-8")
    sliders = re.findall(r'<input type="range" data-axis="(\w+)" min="([\d.]+)" max="([\d.]+)" value="([\d.]+)"', text)
    assert sliders == [("wght", "100", "900", "400")]
    assert "font-variation-settings: var(--wai-variations, normal)" in text


# bad input


def test_font_without_alternates_is_one_line(quicksand: Path, quicksand_bear: Path) -> None:
    with pytest.raises(ConfigError, match="Quicksand-Regular.ttf has no wai-font alternates to show"):
        specimen_html(quicksand)
    with pytest.raises(ConfigError, match="no wai-font alternates of the concept 'cat'"):
        specimen_html(quicksand_bear, "cat")


# behaviour


def test_sample_texts_hold_the_letter() -> None:
    assert sample_word("bear", "B") == "Bear" and sample_word("bear", "X") == "X bear"
    assert "B" in sample_pangram("B") and "g" in sample_pangram("g") and sample_pangram("7").startswith("7 ")
    assert set("abcdefghijklmnopqrstuvwxyz") <= set(sample_pangram("t"))


@needs_chromium
def test_chromium_draws_the_alternate_only_where_b_is(quicksand_bear: Path, tmp_path: Path) -> None:
    pixels = screenshot(quicksand_bear.with_name("QuicksandBear-Regular.specimen.html"), tmp_path)
    left, right = cells(pixels)
    found = bands(left < DARK)
    assert len(found) >= len(WORD_SIZES) + 3, "the page shows fewer sample rows than it has"
    word = found[0]  # the concept word at the largest size
    assert (left[word] < DARK).sum() > 1000, "the default cell has no text"
    changed = np.flatnonzero(np.abs(left[word] - right[word]).max(axis=0) > 32)
    b_end = b_end_px(quicksand_bear, WORD_SIZES[0])
    assert len(changed) > 10, "the ss01 cell looks like the default cell: the alternate was not drawn"
    assert changed.min() >= PAD_PX - 4 and changed.max() < b_end + 4, "pixels differ beyond the B"
    assert np.array_equal(left[word, int(np.ceil(b_end)) + 4 :], right[word, int(np.ceil(b_end)) + 4 :])
    pangram = found[len(WORD_SIZES)]  # SPHINX OF BLACK ...: the B is inside the line
    assert not np.array_equal(left[pangram], right[pangram])


@needs_chromium
def test_chromium_varies_the_letters_with_the_weight_slider(inter_bear: Path, tmp_path: Path) -> None:
    """The base letters follow wght, and so does the alternate drawn at the default and Black masters."""
    page = inter_bear.with_name("InterBear.specimen.html")
    thin_left, thin_right = cells(screenshot(page, tmp_path, "#wght=100", "thin.png"))
    black_left, black_right = cells(screenshot(page, tmp_path, "#wght=900", "black.png"))
    word_thin, word_black = bands(thin_left < DARK)[0], bands(black_left < DARK)[0]
    b_end = int(np.ceil(b_end_px(inter_bear, WORD_SIZES[0])))
    ink = {name: (255 - cell[band]).sum() for name, cell, band in
           (("thin", thin_left, word_thin), ("black", black_left, word_black))}
    assert ink["black"] > 2 * ink["thin"], "wght 900 does not draw darker letters than wght 100"
    ear_thin = (255 - thin_right[word_thin, b_end + 4 :]).sum()
    ear_black = (255 - black_right[word_black, b_end + 4 :]).sum()
    assert ear_black > 2 * ear_thin, "the ss cell's base letters do not follow wght"
    # The alternate itself varies: drawn at wght 900 from its Black drawing, at 100 from its default one
    # (no drawing below the default: the alternate's thinnest is its default).
    alt_thin = (255 - thin_right[:, PAD_PX - 4 : b_end][word_thin]).sum()
    alt_black = (255 - black_right[:, PAD_PX - 4 : b_end][word_black]).sum()
    assert alt_black > 1.3 * alt_thin


def test_build_writes_the_specimen_and_scores_into_report_and_proof(quicksand: Path, tmp_path: Path) -> None:
    """A build with the regularisers alone (no model): B stays B, so it scores as the font's own B."""
    import json

    from wai_font.build import BuildConfig, build
    from wai_font.proof import proof_image
    from wai_font.optimize import OptimizeConfig

    out = tmp_path / "QB-Regular.ttf"
    config = BuildConfig(font=quicksand, concept="bear", glyphs=("B", "zero"), output=out,
                         optimize=OptimizeConfig(steps=2, sds_weight=0.0))
    result = build(config)
    assert result.specimen == tmp_path / "QB-Regular.specimen.html"
    assert result.specimen.read_text(encoding="utf-8") == specimen_html(out, "bear")
    report = json.loads(result.report.read_text())
    assert report["output"]["specimen"] == str(result.specimen)
    scores = report["glyphs"]["B"]["scores"]
    assert scores["top1"] == "B" and scores["legibility"] > 0.9 and scores["style_4way"] == 1.0
    assert report["glyphs"]["zero"]["scores"] is None  # not a letter: no score, no failure
    caption = (f"B.bear: legibility {scores['legibility']:.2f}, 4-way {scores['legibility_4way']:.2f}, "
               f"style {scores['style_4way']:.2f}")
    expected = proof_image(out, "Bear 0", {report["output"]["feature_tag"]: True}, label="bear", notes=[caption])
    shown = Image.open(result.proof)
    assert shown.size == expected.size and shown.tobytes() == expected.tobytes()


@needs_chromium
@pytest.mark.parametrize("width", [800, 1200, 1600])
def test_chromium_fits_every_sample_in_its_cell_and_the_cells_in_the_window(quicksand_bear: Path, tmp_path: Path,
                                                                            width: int) -> None:
    """Issue 21: the 36 px pangram overflowed its 720 px cell, and below 1488 px the right cell lay off screen."""
    found = layout(quicksand_bear.with_name("QuicksandBear-Regular.specimen.html"), tmp_path, width)
    assert found["window"] == width and found["page"] <= width, "the page scrolls sideways"
    samples = found["samples"]
    assert len(samples) == 2 * (len(WORD_SIZES) + 3)
    for sample in samples:
        (cell_left, cell_right), (ink_left, ink_right) = sample["cell"], sample["ink"]
        assert 0 <= cell_left and cell_right <= width, sample
        assert cell_left <= ink_left and ink_right <= cell_right, f"{sample['text']!r} at {sample['size']} px overflows"
    for default, styled in zip(samples[::2], samples[1::2], strict=True):
        widths = [s["cell"][1] - s["cell"][0] for s in (default, styled)]
        assert widths[0] == widths[1] and default["height"] == styled["height"], (default, styled)  # same lines
        assert widths[0] == (CELL_PX if width >= 2 * CELL_PX + 2 * BODY_MARGIN_PX else (width - 2 * BODY_MARGIN_PX) / 2)
    pangram = next(s for s in samples if s["size"] == 36 and s["text"].startswith("SPHINX"))
    assert pangram["height"] > 1.5 * 36 * 1.3  # wrapped (Quicksand's 36 px line is 750 px wide), not cut


@needs_chromium
def test_chromium_shows_every_axis_end_of_a_variable_font_whatever_the_sliders_say(inter_bear: Path,
                                                                                   tmp_path: Path) -> None:
    """Issue 21: only the slider reached the axis ends; now each alternate has a row at wght 100 and at 900."""
    page = inter_bear.with_name("InterBear.specimen.html")
    text = page.read_text(encoding="utf-8")
    assert re.findall(r'data-axis-end="([^"]+)"', text) == ["wght 100", "wght 900"]
    found = layout(page, tmp_path, 1600, "#wght=100")
    ends = [(s["end"], s["variations"]) for s in found["samples"] if s["end"]]
    assert ends == [("wght 100", '"wght" 100')] * 2 + [("wght 900", '"wght" 900')] * 2
    assert {s["variations"] for s in found["samples"] if not s["end"]} == {'"wght" 100'}  # the slider's location
    assert all(s["ink"][1] <= s["cell"][1] for s in found["samples"])
