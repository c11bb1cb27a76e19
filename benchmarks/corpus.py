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

A written font must also shape the input's text as the input does (:func:`_shaping_change`): every
character of the cmap alone, in runs of eight of one script and each letter with marks after it (where
a dotted circle shows), by default and with each of the input's features on (a sample of them:
:data:`SHAPED_TEXTS`), compared by glyph id and position. Otherwise it is ``FAIL: shaping changed``.

Run by hand (it takes a while over all packages; ``--jobs`` runs several fonts at once)::

    OMP_NUM_THREADS=1 .venv/bin/python benchmarks/corpus.py                   # .ci/debian-fonts.txt
    .venv/bin/python benchmarks/corpus.py --fonts /usr/share/fonts/truetype/dejavu/DejaVuSans.ttf

Fonts from PyPI font wheels and npm font packages: fetch the packages into one folder with their
ordinary clients, then name the folder with ``--archives``; the fonts are taken out of each wheel
(``.whl``) and npm tarball (``.tgz``) into a temporary folder, at most ``--per-archive`` from each (the
regular or 400-weight normal style first), and font files lying in the folder are run too::

    mkdir -p /tmp/fontpkgs
    .venv/bin/pip download fontpkg_heebo fontpkg_ramabhadra --no-deps -d /tmp/fontpkgs   # PyPI wheels
    npm pack @fontsource/noto-sans-jp @fontsource-variable/cairo --pack-destination /tmp/fontpkgs
    OMP_NUM_THREADS=1 .venv/bin/python benchmarks/corpus.py --archives /tmp/fontpkgs

``--archives`` alone runs only those fonts; with ``--packages`` as well, the Debian list's fonts too.
It prints one line per font and the counts, and exits 1 when any font failed.
"""

from __future__ import annotations

import argparse
import os
import re
import subprocess
import sys
import tarfile
import tempfile
import unicodedata
import zipfile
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
SHAPED_TEXTS = 3000
"""Texts of the cmap shaped by default before and after (spread evenly over a larger cmap); with each
feature on, the first tenth of them."""
MARKS_PER_LETTER = 8
"""Combining marks of the cmap shaped after each letter."""
ARCHIVES = (".whl", ".tgz")
"""PyPI wheels and npm package tarballs (``npm pack``)."""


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


def _preference(name: str) -> tuple[bool, str]:
    """Regular or 400-weight normal styles first, then by name."""
    lowered = name.lower()
    return (not any(word in lowered for word in ("regular", "-400-normal", "[wght]", "[wdth,wght]")), lowered)


def archive_fonts(folder: Path, into: Path, per_archive: int) -> list[tuple[Path, str]]:
    """``(extracted font, label)`` for up to ``per_archive`` fonts of each wheel and npm tarball in ``folder``,
    and each font file lying in it; the label says where the font came from (``archive!member``)."""
    fonts: list[tuple[Path, str]] = []
    for archive in sorted(folder.iterdir()):
        if archive.is_file() and archive.suffix.lower() in FONT_EXTENSIONS:
            fonts.append((archive, str(archive)))
            continue
        if not archive.is_file() or archive.suffix.lower() not in ARCHIVES:
            continue
        try:
            members = _archive_members(archive)
        except (OSError, zipfile.BadZipFile, tarfile.TarError) as error:
            print(f"unreadable archive {archive}: {error}", file=sys.stderr)
            continue
        chosen = sorted(members, key=lambda member: _preference(Path(member[0]).name))[:per_archive]
        target = into / archive.stem
        target.mkdir(parents=True, exist_ok=True)
        for member, data in chosen:
            path = target / Path(member).name  # flattened: no member writes outside the folder
            path.write_bytes(data)
            fonts.append((path, f"{archive}!{member}"))
    return fonts


def _archive_members(archive: Path) -> list[tuple[str, bytes]]:
    """``(member name, bytes)`` of each font file in a wheel or tarball."""
    found: list[tuple[str, bytes]] = []
    if archive.suffix.lower() == ".whl":
        with zipfile.ZipFile(archive) as wheel:
            for info in wheel.infolist():
                if not info.is_dir() and info.filename.lower().endswith(FONT_EXTENSIONS):
                    found.append((info.filename, wheel.read(info)))
        return found
    with tarfile.open(archive, "r:gz") as tarball:
        for info in tarball.getmembers():
            if info.isfile() and info.name.lower().endswith(FONT_EXTENSIONS):
                handle = tarball.extractfile(info)
                if handle is not None:
                    found.append((info.name, handle.read()))
    return found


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


def _hb_font(path: Path, face: int | None = None):
    """HarfBuzz's font of the file (one face of a collection); a WOFF/WOFF2 unwrapped first."""
    import io

    import uharfbuzz as hb
    from fontTools.ttLib import TTFont

    data = path.read_bytes()
    if data[:4] in (b"wOFF", b"wOF2"):  # HarfBuzz reads sfnt data only
        ttfont = TTFont(io.BytesIO(data))
        ttfont.flavor = None
        buffer = io.BytesIO()
        ttfont.save(buffer)
        data = buffer.getvalue()
    return hb.Font(hb.Face(data, face or 0))


def _shaped(output: Path, text: str, features: dict) -> list[int]:
    return [glyph[0] for glyph in _layout(_hb_font(output), text, features)]


def _layout(font, text: str, features: dict) -> list[tuple[int, int, int, int, int]]:
    import uharfbuzz as hb

    shaped = hb.Buffer()
    shaped.add_str(text)
    shaped.guess_segment_properties()
    hb.shape(font, shaped, features)
    return [(info.codepoint, info.cluster, pos.x_advance, pos.x_offset, pos.y_offset)
            for info, pos in zip(shaped.glyph_infos, shaped.glyph_positions)]


def _cmap_texts(source, face: int | None) -> list[str]:
    """Each character of the cmap alone, runs of eight characters of one script, and letters each followed by
    each of the first :data:`MARKS_PER_LETTER` marks (at most :data:`SHAPED_TEXTS` texts in all)."""
    from fontTools.ttLib import TTFont
    from fontTools.unicodedata import script

    ttfont = TTFont(source, fontNumber=face if face is not None else -1, lazy=True)
    chars = [chr(code) for code in sorted(ttfont.getBestCmap() or {})]
    by_script: dict[str, list[str]] = {}
    for char in chars:
        by_script.setdefault(script(char), []).append(char)
    runs = ["".join(members[start:start + 8]) for members in by_script.values() for start in range(0, len(members), 8)]
    # A letter with a mark after it: where a shaper of the letter's script inserts a dotted circle or attaches it.
    marks = [char for char in chars if unicodedata.category(char).startswith("M")][:MARKS_PER_LETTER]
    letters = [char for char in chars if unicodedata.category(char)[0] in "LNS" and script(char) not in ("Zyyy", "Zinh")]
    texts = runs + [letter + mark for letter in letters for mark in marks] + chars
    if len(texts) > SHAPED_TEXTS:
        step = len(texts) / SHAPED_TEXTS
        texts = [texts[int(index * step)] for index in range(SHAPED_TEXTS)]
    return texts


def _shaping_change(source: Path, output: Path, face: int | None) -> str | None:
    """The first text (and features) the output shapes otherwise than the input, or None."""
    from fontTools.ttLib import TTFont

    before, after = _hb_font(source, face), _hb_font(output)
    texts = _cmap_texts(source, face)
    ttfont = TTFont(source, fontNumber=face if face is not None else -1, lazy=True)
    tags = sorted({record.FeatureTag for tag in ("GSUB", "GPOS") if tag in ttfont
                   and ttfont[tag].table.FeatureList is not None for record in ttfont[tag].table.FeatureList.FeatureRecord})
    for features, sample in [({}, texts)] + [({tag: True}, texts[: max(1, len(texts) // 10)]) for tag in tags]:
        for text in sample:
            if _layout(before, text, features) != _layout(after, text, features):
                return f"shaping changed: {text!r} with {features or 'default features'}"
    return None


def _check_output(source_path: Path, output: Path, stdout: str, stderr: str, char: str | None, work: Path,
                  face: int | None = None) -> str | None:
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
    changed = _shaping_change(source_path, output, face)
    if changed is not None:
        return changed
    if char is None:
        return None  # an unencoded glyph: add's own HarfBuzz check is all there is
    alt = TTFont(output, lazy=True).getGlyphID(match["alt"])
    if tag is not None and alt not in _shaped(output, char, {tag: True}):
        return f"HarfBuzz does not reach {match['alt']} with {tag}, which add printed"
    if salt is not None and alt not in _shaped(output, char, {"salt": int(salt)}):
        return f"HarfBuzz does not reach {match['alt']} with salt {salt}, which add printed"
    return None


def run_font(path: Path, timeout: float, label: str | None = None) -> Outcome:
    """Add a bear alternate to one font and judge the result (in a temporary folder, removed after);
    ``label`` names the font in the report (its path by default)."""
    label = label or str(path)
    face = 0 if path.suffix.lower() in COLLECTIONS else None
    with tempfile.TemporaryDirectory() as folder:
        work = Path(folder)
        try:
            glyph, svg, char = _prepare(path, work, face)
        except Exception as error:  # the script's own preparation must not hide the other fonts
            return Outcome(label, "FAIL", f"could not prepare the outline: {type(error).__name__}: {error}")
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
            return Outcome(label, "FAIL", f"add ran over {timeout:.0f} s")
        errors = done.stderr.strip().splitlines()
        if done.returncode != 0:
            error_lines = [line for line in errors if not line.startswith("warning:")]
            if len(error_lines) == 1 and error_lines[0].startswith("error: ") and not output.exists():
                return Outcome(label, "refused", error_lines[0][len("error: "):])
            return Outcome(label, "FAIL", f"exit {done.returncode}: {errors[-1] if errors else '(no message)'}")
        try:
            reason = _check_output(path, output, done.stdout, done.stderr, char, work, face)
        except Exception as error:  # one font's broken check must not hide the other fonts
            reason = f"could not check the output: {type(error).__name__}: {error}"
        return Outcome(label, "FAIL", reason) if reason else Outcome(label, "pass")


def _collection_is_cff(path: Path) -> bool:
    from fontTools.ttLib import TTCollection

    return "CFF " in TTCollection(path, lazy=True).fonts[0]


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--packages", type=Path, default=None,
                        help="file of Debian package names, one a line (default: .ci/debian-fonts.txt, "
                             "unless --fonts or --archives is given)")
    parser.add_argument("--fonts", type=Path, nargs="+", help="these font files instead of the packages' fonts")
    parser.add_argument("--archives", type=Path,
                        help="a folder of PyPI font wheels (.whl) and npm font packages (.tgz): their fonts instead "
                             "(with --packages given too, as well as the packages' fonts)")
    parser.add_argument("--per-archive", type=int, default=2, help="fonts taken from one wheel or tarball")
    parser.add_argument("--jobs", type=int, default=1, help="fonts run at once")
    parser.add_argument("--timeout", type=float, default=600.0, help="seconds one add may take")
    args = parser.parse_args(argv)
    with tempfile.TemporaryDirectory() as extracted:
        fonts = [(path, str(path)) for path in args.fonts or []]
        if args.archives is not None:
            fonts += archive_fonts(args.archives, Path(extracted), max(1, args.per_archive))
        if args.packages is not None or (not args.fonts and args.archives is None):
            packages = args.packages or REPO / ".ci" / "debian-fonts.txt"
            fonts += [(path, str(path)) for path in package_fonts(read_packages(packages))]
        outcomes = []
        with ThreadPoolExecutor(max_workers=max(1, args.jobs)) as pool:
            for outcome in pool.map(lambda font: run_font(font[0], args.timeout, font[1]), fonts):
                print(outcome.line(), flush=True)
                outcomes.append(outcome)
    counts = {status: sum(o.status == status for o in outcomes) for status in ("pass", "refused", "FAIL")}
    print(f"{len(outcomes)} fonts: {counts['pass']} pass, {counts['refused']} refused, {counts['FAIL']} FAIL")
    return 1 if counts["FAIL"] else 0


if __name__ == "__main__":
    sys.exit(main())
