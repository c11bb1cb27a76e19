"""Cut published designspace projects down to a few glyphs for the tests (run once; the output is committed).

    python -m tests.data.cut_sources source-code-pro SOURCE_CODE_PRO_GIT_DIR
    python -m tests.data.cut_sources roboto-flex ROBOTO_FLEX_GIT_DIR

Each project is exported from its repository at the pinned commit (``git archive``), its UFOs keep only
:data:`KEEP` (components of other glyphs decomposed), kerning, groups and the glyph-order lib keys follow,
and each feature file keeps the statements whose glyphs all remain (classes lose the others). The
folder layout, the include statements and every other byte of a feature file that needs no cutting
stay as published. Roboto Flex's own designspace varies along 13 axes; the test source's document is
that one cut to its wght axis, the three wght masters of ``Mains`` and the wght rules (:func:`_flex_document`).
"""

from __future__ import annotations

import io
import shutil
import subprocess
import sys
import tarfile
from pathlib import Path

import ufoLib2
from fontTools.feaLib import ast
from fontTools.feaLib.error import FeatureLibError
from fontTools.feaLib.lexer import Lexer
from fontTools.feaLib.parser import Parser
from fontTools.pens.pointPen import SegmentToPointPen
from fontTools.pens.recordingPen import DecomposingRecordingPen

HERE = Path(__file__).parent

SOURCE_CODE_PRO = {
    "commit": "2742c35",
    "folder": "source-code-pro",
    "keep": [".notdef", "space", "A", "B", "H", "O", "R", "a", "e", "zero", "zero.0", "acutecmb", "acutecmb.cap",
             "Aacute", "aacute"],
    "paths": ["LICENSE.md", "buildVFs.py", "featuresVF.fea", "familyTables.fea", "familynameIDs.fea", "familynameIDsVF.fea",
              "familyOS2.fea", "familyWidthsAdjust.fea", "Upright/familyGSUB.fea", "Upright/familyUnicodeRange.fea",
              "Upright/SourceCodeVF-Upright.designspace", "Upright/Poles/STAT.fea", "Upright/Poles/nameIDs.fea",
              "Upright/Poles/familyVersion.fea", "Upright/Poles/pole_0/SourceCode-ExtraLight.ufo",
              "Upright/Poles/pole_1/SourceCode-Upright.ufo", "Upright/Poles/pole_2/SourceCode-Black.ufo",
              *(f"Upright/Instances/{style}/{name}.fea" for style in ("ExtraLight", "Regular", "Black")
                for name in ("os2", "markclasses", "mark", "mkmk"))],
}


ROBOTO_FLEX = {
    "commit": "739e06d",
    "folder": "roboto-flex",
    "keep": [".notdef", "space", "B", "H", "O", "f", "i", "fi", "zero", "zero.prop", "dollar", "dollar.rvrn"],
    "paths": ["OFL.txt", "sources/RobotoFlex.designspace", "sources/1A-drawings/features/RobotoFlex.fea",
              *(f"sources/1A-drawings/Mains/RobotoFlex_wght{weight}.ufo" for weight in (100, 400, 1000))],
}


def _flex_document(target: Path, keep: set[str]) -> None:
    """``sources/RobotoFlex.designspace`` cut to the wght axis, the Mains wght masters and their rules."""
    from fontTools.designspaceLib import DesignSpaceDocument

    path = target / "sources" / "RobotoFlex.designspace"
    document = DesignSpaceDocument.fromfile(path)
    document.axes = [axis for axis in document.axes if axis.name == "wght"]
    document.sources = [source for source in document.sources
                        if source.filename.startswith("1A-drawings/Mains/RobotoFlex_wght")]
    for source in document.sources:
        source.location = {"wght": source.location["wght"]}
    rules = []
    for rule in document.rules:
        if all(condition["name"] == "wght" for conditions in rule.conditionSets for condition in conditions) and all(
                a in keep and b in keep for a, b in rule.subs):
            rules.append(rule)
    document.rules = rules
    document.instances = []
    document.write(path)


def _export(git_dir: Path, commit: str, paths: list[str], target: Path) -> None:
    data = subprocess.run(["git", "--git-dir", str(git_dir), "archive", "--format=tar", commit, *paths],
                          check=True, capture_output=True).stdout
    with tarfile.open(fileobj=io.BytesIO(data)) as archive:
        archive.extractall(target, filter="data")


def _cut_ufo(path: Path, keep: set[str]) -> set[str]:
    font = ufoLib2.Font.open(path)
    every = set(font.keys())
    for layer in font.layers:
        for glyph in list(layer):
            if glyph.name not in keep:
                continue
            if any(c.baseGlyph not in keep for c in glyph.components):
                recording = DecomposingRecordingPen(layer)
                glyph.draw(recording)
                glyph.clearContours()
                glyph.clearComponents()
                recording.replay(SegmentToPointPen(glyph.getPointPen()))
        for name in list(layer.keys()):
            if name not in keep:
                del layer[name]
    font.groups = {g: [m for m in members if m in keep] for g, members in font.groups.items()}
    font.groups = {g: members for g, members in font.groups.items() if members}
    known = keep | set(font.groups)
    font.kerning = {pair: value for pair, value in font.kerning.items() if set(pair) <= known}
    for key in ("public.glyphOrder",):
        if key in font.lib:
            font.lib[key] = [name for name in font.lib[key] if name in keep]
    for key in ("public.postscriptNames", "public.openTypeCategories"):
        if key in font.lib:
            font.lib[key] = {name: value for name, value in font.lib[key].items() if name in keep}
    font.save(path, overwrite=True)
    return every


class _Pruner:
    def __init__(self, keep: set[str]) -> None:
        self.keep = keep
        self.dropped: set[str] = set()
        self.marks: set[str] = set()

    def glyphs_ok(self, value) -> bool:
        if isinstance(value, ast.GlyphName):
            return value.glyph in self.keep
        if isinstance(value, ast.GlyphClass):
            value.glyphs = [g for g in value.glyphs if g in self.keep]
            value.original, value.curr = [], len(value.glyphs)
            return bool(value.glyphs)
        if isinstance(value, ast.GlyphClassName):
            return value.glyphclass.name not in self.dropped
        if isinstance(value, ast.MarkClassName):
            return value.markClass.name in self.marks
        if isinstance(value, ast.MarkClass):
            return value.name in self.marks
        if isinstance(value, ast.LookupBlock):
            return value.name not in self.dropped
        if isinstance(value, (list, tuple)):
            return all(self.glyphs_ok(item) for item in value)
        if isinstance(value, dict):
            return all(self.glyphs_ok(item) for item in value.values())
        if isinstance(value, ast.LigatureSubstStatement) and value.replacement not in self.keep:
            return False  # its ligature is a plain glyph name
        if isinstance(value, ast.Element) and not isinstance(value, ast.Block):
            return all(self.glyphs_ok(item) for name, item in vars(value).items() if name != "location")
        return True

    def prune(self, statements: list) -> list:
        kept = []
        for statement in statements:
            if isinstance(statement, ast.GlyphClassDefinition):
                if not self.glyphs_ok(statement.glyphs):
                    self.dropped.add(statement.name)
                    continue
            elif isinstance(statement, ast.MarkClassDefinition):
                if not self.glyphs_ok(statement.glyphs):
                    continue
                self.marks.add(statement.markClass.name)
            elif isinstance(statement, ast.Block):
                statement.statements = self.prune(statement.statements)
                real = [s for s in statement.statements if not isinstance(s, ast.Comment)]
                if isinstance(statement, (ast.LookupBlock, ast.FeatureBlock)) and not any(
                        not isinstance(s, (ast.LookupFlagStatement, ast.ScriptStatement, ast.LanguageStatement))
                        for s in real):
                    if isinstance(statement, ast.LookupBlock):
                        self.dropped.add(statement.name)
                    continue
            elif not self.glyphs_ok(statement):
                continue
            kept.append(statement)
        return kept


def _parse(prelude: str, text: str, every: set[str]) -> tuple[list, list] | None:
    """The statements of ``prelude`` and of ``text`` after it, ``text`` parsed at the top level or, a fragment
    included inside a feature block, as one; None for a fragment of a table block (no glyph names there)."""
    names = sorted(every)
    head = Parser(io.StringIO(prelude), glyphNames=names, followIncludes=False).parse().statements if prelude else []
    try:
        statements = Parser(io.StringIO(prelude + text), glyphNames=names, followIncludes=False).parse().statements
        return statements[:len(head)], statements[len(head):]
    except FeatureLibError:
        pass
    names_used = {token for kind, token, _ in Lexer(text, "fragment") if kind == Lexer.NAME}
    if not names_used & every:
        return None  # a fragment of a table block: no glyph names to cut
    try:
        wrapped = Parser(io.StringIO(f"{prelude}feature wrap {{\n{text}\n}} wrap;\n"), glyphNames=names,
                         followIncludes=False).parse().statements
    except FeatureLibError:
        return None
    return wrapped[:-1], wrapped[-1].statements


def _cut_features(path: Path, every: set[str], keep: set[str]) -> None:
    text = path.read_text(encoding="utf-8-sig")
    # mark.fea and mkmk.fea use the mark classes markclasses.fea defines before them.
    prelude = path.with_name("markclasses.fea") if path.name in ("mark.fea", "mkmk.fea") else None
    parsed = _parse(prelude.read_text(encoding="utf-8-sig") + "\n" if prelude else "", text, every)
    if parsed is None:
        return
    head, own = parsed
    before = "\n".join(s.asFea() for s in own)
    pruner = _Pruner(keep)
    pruner.prune(head)
    after = "\n".join(s.asFea() for s in pruner.prune(own))
    if after != before:
        path.write_text(f"# Cut by tests/data/cut_sources.py to the glyphs the test source keeps.\n{after}\n")


def cut(git_dir: Path, project: dict) -> None:
    target = HERE / project["folder"]
    readme = (target / "README.md").read_bytes() if (target / "README.md").exists() else None
    shutil.rmtree(target, ignore_errors=True)
    target.mkdir()
    if readme is not None:
        (target / "README.md").write_bytes(readme)
    _export(git_dir, project["commit"], project["paths"], target)
    keep = set(project["keep"])
    every: set[str] = set()
    for ufo in sorted(target.rglob("*.ufo")):
        every |= _cut_ufo(ufo, keep)
    for fea in sorted(target.rglob("*.fea")):
        _cut_features(fea, every, keep)


if __name__ == "__main__":
    projects = {"source-code-pro": SOURCE_CODE_PRO, "roboto-flex": ROBOTO_FLEX}
    cut(Path(sys.argv[2]), projects[sys.argv[1]])
    if sys.argv[1] == "roboto-flex":
        _flex_document(HERE / ROBOTO_FLEX["folder"], set(ROBOTO_FLEX["keep"]))
