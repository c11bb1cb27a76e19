"""Run ``wai-font add`` over every font a list of Debian font packages installs, as a foundry would.

For each font file that ``dpkg -L PACKAGE`` lists (.ttf .otf .ttc .otc .woff .woff2; face 0 of a
collection), the script picks a glyph X (the first of A, B, a, the font's first letter, any glyph with
contours), writes X's own outline slightly sheared and squeezed as a glyph SVG, and runs the installed
command line as a user would::

    wai-font add FONT --glyph X --concept bear --outline X.svg -o OUT

Then it judges what came back:

* ``pass``: exit 0, OTS accepts the output, and HarfBuzz shapes X's character to the alternate with the
  stylistic set ``add`` printed (and with the ``salt`` value it printed).
* ``refused: <line>``: a non-zero exit with exactly one ``error:`` line on stderr and nothing written.
* ``FAIL: <reason>``: anything else (a traceback, several lines, OTS rejecting the output, an
  alternate HarfBuzz does not reach, an index it does not give, a timeout).

Run by hand (it takes a while over all packages; ``--jobs`` runs several fonts at once)::

    OMP_NUM_THREADS=1 .venv/bin/python benchmarks/corpus.py                   # .ci/debian-fonts.txt
    .venv/bin/python benchmarks/corpus.py --fonts /usr/share/fonts/truetype/dejavu/DejaVuSans.ttf

It prints one line per font and the counts, and exits 1 when any font failed.
"""

from __future__ import annotations

import argparse
import os
import re
import subprocess
import sys
import tempfile
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass
from pathlib import Path

import numpy as np

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO))

FONT_EXTENSIONS = (".ttf", ".otf", ".ttc", ".otc", ".woff", ".woff2")
COLLECTIONS = (".ttc", ".otc")
FIRST_CHOICES = ("A", "B", "a")
CANDIDATES = 40
"""Glyphs with contours looked at, in order of preference, for one that text shows."""
REACH_RE = re.compile(
    r"^  (?P<base>\S+) -> (?P<alt>\S+)  \((?:(?P<tag>ss\d\d) '.*'|salt only|not reached by any feature), "
    r"(?:salt (?P<salt>\d+)|no salt)\)$"
)
"""The line ``wai-font add`` prints per alternate: ``  B -> B.bear  (ss01 'bear', salt 1)``."""


@dataclass(frozen=True)
class Outcome:
    font: str
    status: str
    """``pass``, ``refused`` or ``FAIL``."""
    detail: str = ""

    def line(self) -> str:
        return f"{self.status}: {self.detail}  {self.font}" if self.detail else f"{self.status}  {self.font}"


def package_fonts(packages: list[str]) -> list[Path]:
    """Font files the installed packages hold, in package then path order."""
    fonts: list[Path] = []
    for package in packages:
        listing = subprocess.run(["dpkg", "-L", package], capture_output=True, text=True, check=False)
        if listing.returncode != 0:
            print(f"not installed: {package}", file=sys.stderr)
            continue
        paths = sorted({Path(line) for line in listing.stdout.splitlines() if line.lower().endswith(FONT_EXTENSIONS)})
        fonts += [path for path in paths if path.is_file() and not path.is_symlink()]
    return fonts


def read_packages(path: Path) -> list[str]:
    lines = (line.split("#", 1)[0].strip() for line in path.read_text().splitlines())
    return [line for line in lines if line]


def _choose_glyph(font):
    """``(glyph name, its outline)``: the first of A, B, a, the first letter, any glyph with contours.

    A glyph text never shows (Noto Nastaliq's first letter is always replaced by its joined forms) is
    passed over, as a user would: ``add`` warns about it, and its alternate would be dead.
    """
    from wai_font.errors import WaiFontError
    from wai_font.fontio import read_glyph, resolve_glyph
    from wai_font.fontio.binary.features import GsubShaper

    names = []
    for spec in FIRST_CHOICES:
        try:
            names.append(resolve_glyph(font, spec))
        except WaiFontError:
            continue
    cmap = font.character_map()
    names += [cmap[code] for code in sorted(cmap) if chr(code).isalpha()]
    # Then any encoded glyph, then any other; never glyph 0, the missing-character box.
    names += [cmap[code] for code in sorted(cmap)] + font.glyph_names[1:]
    drawn = []
    for name in dict.fromkeys(names):
        try:
            glyph = read_glyph(font, name)
        except WaiFontError:
            continue
        if glyph.contours:
            drawn.append(glyph)
        if len(drawn) == CANDIDATES:
            break
    if font.ttfont is None or not drawn:
        return (drawn[0].name, drawn[0]) if drawn else None
    shaper = GsubShaper(font.ttfont, [glyph.name for glyph in drawn])
    fates = [shaper.fate(glyph.name) for glyph in drawn]
    shown = [glyph for glyph, fate in zip(drawn, fates) if fate is None or fate.shown]
    chosen = (shown or drawn)[0]
    return chosen.name, chosen


def _deformed(contours) -> list[np.ndarray]:
    """The outline sheared by 0.08 and squeezed to 94% around its centre: clearly another drawing."""
    result = []
    for contour in contours:
        points = np.asarray(contour, dtype=np.float64)
        centre = points.mean(axis=0)
        x, y = points[:, 0] - centre[0], points[:, 1] - centre[1]
        result.append(np.stack([centre[0] + 0.94 * x + 0.08 * y, centre[1] + 0.97 * y], axis=1))
    return result


def _prepare(path: Path, work: Path, face: int | None) -> tuple[str, Path, str | None]:
    """``(--glyph value, SVG path, base character)``; a plain square when the font cannot be opened here.

    A font that cannot be opened here is still handed to ``add``, so its refusal is ``add``'s own line.
    """
    from wai_font.errors import WaiFontError
    from wai_font.fontio import open_font
    from wai_font.fontio.svg import glyph_svg

    svg = work / "outline.svg"
    square = [np.array([[100, 0], [100, 233], [100, 467], [100, 700], [333, 700], [567, 700], [800, 700],
                        [800, 467], [800, 233], [800, 0], [567, 0], [333, 0]], dtype=np.float64)]
    try:
        font = open_font(path, face) if face is not None else open_font(path)
        chosen = _choose_glyph(font)
    except WaiFontError:
        svg.write_text(glyph_svg(square, ascender=800, descender=-200, advance=900, name="A"))
        return "A", svg, None
    if chosen is None:
        svg.write_text(glyph_svg(square, ascender=800, descender=-200, advance=900, name="A"))
        return "A", svg, None
    name, glyph = chosen
    metrics = font.metrics
    contours = _deformed(glyph.contours)
    svg.write_text(glyph_svg(contours, ascender=metrics.ascender, descender=metrics.descender,
                             advance=glyph.advance, name=name))
    char = chr(glyph.unicode) if glyph.unicode is not None else None
    return name, svg, char


def _output_name(path: Path, is_cff: bool) -> str:
    """``Stem-bear.ext``; one face of a collection is written as a single .ttf or .otf."""
    extension = path.suffix.lower()
    if extension in COLLECTIONS:
        extension = ".otf" if is_cff else ".ttf"
    return f"{path.stem}-bear{extension}"


def _shaped(output: Path, text: str, features: dict) -> list[int]:
    import uharfbuzz as hb
    from fontTools.ttLib import TTFont

    data = output.read_bytes()
    if output.suffix.lower() in (".woff", ".woff2"):  # HarfBuzz reads sfnt data only
        import io

        ttfont = TTFont(io.BytesIO(data))
        ttfont.flavor = None
        buffer = io.BytesIO()
        ttfont.save(buffer)
        data = buffer.getvalue()
    font = hb.Font(hb.Face(data))
    shaped = hb.Buffer()
    shaped.add_str(text)
    shaped.guess_segment_properties()
    hb.shape(font, shaped, features)
    return [info.codepoint for info in shaped.glyph_infos]


def _check_output(source_path: Path, output: Path, stdout: str, stderr: str, char: str | None, work: Path) -> str | None:
    """The reason the written font is wrong, or None."""
    import ots
    from fontTools.ttLib import TTFont

    if not output.exists():
        return "exit 0 but no output"
    sanitized = ots.sanitize(str(output), str(work / "sanitized"), capture_output=True)
    if sanitized.returncode != 0:
        lines = (sanitized.stdout + sanitized.stderr).decode(errors="replace").strip().splitlines()
        source = ots.sanitize(str(source_path), str(work / "sanitized-input"), capture_output=True)
        also = " (the input too)" if source.returncode != 0 else " (the input passes)"
        return f"OTS rejects the output{also}: {lines[-1] if lines else sanitized.returncode}"
    reaches = [match for line in stdout.splitlines() if (match := REACH_RE.match(line))]
    if len(reaches) != 1:
        return f"add printed no alternate line: {stdout.strip().splitlines()[-1:]}"
    match = reaches[0]
    tag, salt = match["tag"], match["salt"]
    warnings = [line for line in stderr.splitlines() if line.startswith("warning:")]
    if tag is None and salt is None:
        return "no feature reaches the alternate" + (f" ({warnings[0]})" if warnings else " and no warning says so")
    if char is None:
        return None  # an unencoded glyph: add's own HarfBuzz check is all there is
    alt = TTFont(output, lazy=True).getGlyphID(match["alt"])
    if tag is not None and alt not in _shaped(output, char, {tag: True}):
        return f"HarfBuzz does not reach {match['alt']} with {tag}, which add printed"
    if salt is not None and alt not in _shaped(output, char, {"salt": int(salt)}):
        return f"HarfBuzz does not reach {match['alt']} with salt {salt}, which add printed"
    return None


def run_font(path: Path, timeout: float) -> Outcome:
    """Add a bear alternate to one font and judge the result (in a temporary folder, removed after)."""
    face = 0 if path.suffix.lower() in COLLECTIONS else None
    with tempfile.TemporaryDirectory() as folder:
        work = Path(folder)
        try:
            glyph, svg, char = _prepare(path, work, face)
        except Exception as error:  # the script's own preparation must not hide the other fonts
            return Outcome(str(path), "FAIL", f"could not prepare the outline: {type(error).__name__}: {error}")
        is_cff = path.suffix.lower() == ".otc" or (path.suffix.lower() == ".ttc" and _collection_is_cff(path))
        output = work / _output_name(path, is_cff)
        command = [str(Path(sys.executable).parent / "wai-font"), "add", str(path), "--glyph", glyph,
                   "--concept", "bear", "--outline", str(svg), "-o", str(output), "--force"]
        if face is not None:
            command += ["--face", str(face)]
        environment = dict(os.environ, OMP_NUM_THREADS="1", SOURCE_DATE_EPOCH="1700000000")
        try:
            done = subprocess.run(command, capture_output=True, text=True, timeout=timeout, env=environment, check=False)
        except subprocess.TimeoutExpired:
            return Outcome(str(path), "FAIL", f"add ran over {timeout:.0f} s")
        errors = done.stderr.strip().splitlines()
        if done.returncode != 0:
            error_lines = [line for line in errors if not line.startswith("warning:")]
            if len(error_lines) == 1 and error_lines[0].startswith("error: ") and not output.exists():
                return Outcome(str(path), "refused", error_lines[0][len("error: "):])
            return Outcome(str(path), "FAIL", f"exit {done.returncode}: {errors[-1] if errors else '(no message)'}")
        reason = _check_output(path, output, done.stdout, done.stderr, char, work)
        return Outcome(str(path), "FAIL", reason) if reason else Outcome(str(path), "pass")


def _collection_is_cff(path: Path) -> bool:
    from fontTools.ttLib import TTCollection

    return "CFF " in TTCollection(path, lazy=True).fonts[0]


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--packages", type=Path, default=REPO / ".ci" / "debian-fonts.txt",
                        help="file of Debian package names, one a line (default: .ci/debian-fonts.txt)")
    parser.add_argument("--fonts", type=Path, nargs="+", help="these font files instead of the packages' fonts")
    parser.add_argument("--jobs", type=int, default=1, help="fonts run at once")
    parser.add_argument("--timeout", type=float, default=600.0, help="seconds one add may take")
    args = parser.parse_args(argv)
    fonts = args.fonts or package_fonts(read_packages(args.packages))
    outcomes = []
    with ThreadPoolExecutor(max_workers=max(1, args.jobs)) as pool:
        for outcome in pool.map(lambda path: run_font(path, args.timeout), fonts):
            print(outcome.line(), flush=True)
            outcomes.append(outcome)
    counts = {status: sum(o.status == status for o in outcomes) for status in ("pass", "refused", "FAIL")}
    print(f"{len(outcomes)} fonts: {counts['pass']} pass, {counts['refused']} refused, {counts['FAIL']} FAIL")
    return 1 if counts["FAIL"] else 0


if __name__ == "__main__":
    sys.exit(main())
