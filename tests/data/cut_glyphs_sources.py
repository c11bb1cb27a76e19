"""Cut published Glyphs sources down to a few glyphs for the tests (run once; the output is committed).

    python -m tests.data.cut_glyphs_sources familjen-grotesk FAMILJEN_GROTESK_GIT_DIR
    python -m tests.data.cut_glyphs_sources sudo SUDO_FONT_GIT_DIR
    python -m tests.data.cut_glyphs_sources noto-sans-osage NOTO_OSAGE_GIT_DIR
    python -m tests.data.cut_glyphs_sources source-code-pro-glyphs

The first three are read from their repositories at the pinned commit (``git show``). The cut works on
the text, as Glyphs wrote it (:mod:`wai_font.fontio.glyphsapp.plist`): glyphs outside ``keep`` are
removed, and so are the classes, feature prefixes and features whose code names a removed glyph or a
removed class, and the kerning pairs of removed glyphs; every other byte stays as published, so the
writer's byte-for-byte test sees Glyphs' own formatting. A ``.glyphspackage`` keeps the glyph files of
``keep`` unchanged and its ``order.plist`` lists only them. Noto Sans Osage (85 glyphs) is kept whole.
The last one is converted by glyphsLib (``to_glyphs``) from the Source Code Pro designspace already in
``tests/data/source-code-pro`` (wght masters only), so one test source is what glyphsLib itself writes.
"""

from __future__ import annotations

import re
import subprocess
import sys
from pathlib import Path

from wai_font.fontio.glyphsapp.plist import Node, parse

HERE = Path(__file__).parent

SOURCES = {
    "familjen-grotesk": {"commit": "de7dfe0", "file": "sources/FamiljenGrotesk.glyphs",
                         "keep": ["space", "A", "B", "H", "O", "T", "V", "n", "o", "dollar", "period", "registered",
                                  "registered.ss05"]},
    "sudo": {"commit": "95e4ab3d", "file": "sources-design/Sudo.glyphspackage",
             "keep": ["space", "A", "B", "H", "O", "Q", "V", "n", "o", "period"]},
    "noto-sans-osage": {"commit": "57f0aa8", "file": "sources/NotoSansOsage.glyphs", "keep": None},
}
_WORD = re.compile(r"@?[A-Za-z0-9_.\-]+")


def _git(git_dir: Path, commit: str, path: str) -> str:
    return subprocess.run(["git", f"--git-dir={git_dir}", "show", f"{commit}:{path}"], check=True,
                          capture_output=True, text=True).stdout


def _entry_span(text: str, node: Node, index: int) -> tuple[int, int]:
    """The span of a dict's ``index``-th entry, its ``;`` and the line break after it."""
    _, value, start = node.entries[index]
    end = text.index(";", value.end) + 1
    return start, end + 1 if text[end:end + 1] == "\n" else end


def _cut(text: str, removed: set[str]) -> str:
    """The file's text without the glyphs in ``removed`` and everything naming them."""
    root = parse(text)

    def doomed(item: Node, gone: set[str]) -> bool:
        code = item.get("code")
        return bool(code is not None and set(_WORD.findall(code.value)) & (removed | gone))

    classes = root.get("classes")
    gone: set[str] = set()
    while True:  # a class naming a removed class goes too
        more = {"@" + item.get("name").value for item in (classes.items if classes is not None else [])
                if doomed(item, gone)}
        if more <= gone:
            break
        gone |= more
    spans: list[tuple[int, int]] = []
    for key, test in (("glyphs", lambda item: item.get("glyphname").value in removed),
                      ("classes", lambda item: doomed(item, gone)),
                      ("featurePrefixes", lambda item: doomed(item, gone)),
                      ("features", lambda item: doomed(item, gone))):
        node = root.get(key)
        doomed_items = [index for index, item in enumerate(node.items) if test(item)] if node is not None else []
        spans += _list_cut(text, node, doomed_items)
    groups = _kept_groups(root, removed)
    for key in ("kerning", "kerningLTR"):
        kerning = root.get(key)
        for _, per_master, _ in kerning.entries if kerning is not None else []:
            for index, (left, rights, _) in enumerate(per_master.entries):
                if not _kept(left, removed, groups):
                    spans.append(_entry_span(text, per_master, index))
                    continue
                for inner, (right, _, _) in enumerate(rights.entries):
                    if not _kept(right, removed, groups):
                        spans.append(_entry_span(text, rights, inner))
    merged: list[list[int]] = []
    for start, end in sorted(spans):
        if merged and start <= merged[-1][1]:
            merged[-1][1] = max(merged[-1][1], end)
        else:
            merged.append([start, end])
    result = text
    for start, end in reversed(merged):
        result = result[:start] + result[end:]
    return result


def _list_cut(text: str, node: Node | None, doomed: list[int]) -> list[tuple[int, int]]:
    """The spans that remove the ``doomed`` items of a list, separators included, the rest kept as they are."""
    if node is None or not doomed:
        return []
    kept = [index for index in range(len(node.items)) if index not in doomed]
    if not kept:
        return [(node.start + 1, node.end - 1)]
    spans = []
    for index in doomed:
        item = node.items[index]
        following = next((k for k in kept if k > index), None)
        if following is not None:
            spans.append((item.start, node.items[index + 1].start))
        else:
            previous = max(k for k in kept if k < index)
            spans.append((node.items[previous].end, item.end))
    return spans


def _kept_groups(root: Node, removed: set[str]) -> set[str]:
    groups = set()
    glyphs = root.get("glyphs")
    for item in glyphs.items if glyphs is not None else []:
        if item.get("glyphname").value in removed:
            continue
        for key, side in (("leftKerningGroup", "R"), ("kernLeft", "R"), ("rightKerningGroup", "L"), ("kernRight", "L")):
            group = item.get(key)
            if group is not None:
                groups.add(f"@MMK_{side}_{group.value}")
    return groups


def _kept(name: str, removed: set[str], groups: set[str]) -> bool:
    return name in groups if name.startswith("@") else name not in removed


def cut_file(git_dir: Path, spec: dict, folder: Path) -> None:
    text = _git(git_dir, spec["commit"], spec["file"])
    if spec["keep"] is not None:
        every = {item.get("glyphname").value for item in parse(text).get("glyphs").items}
        text = _cut(text, every - set(spec["keep"]))
    (folder / Path(spec["file"]).name).write_text(text, encoding="utf-8")


def cut_package(git_dir: Path, spec: dict, folder: Path) -> None:
    package = folder / Path(spec["file"]).name
    (package / "glyphs").mkdir(parents=True, exist_ok=True)
    order = parse(_git(git_dir, spec["commit"], f"{spec['file']}/order.plist"))
    every = {item.value for item in order.items}
    keep = [item.value for item in order.items if item.value in spec["keep"]]
    info = _git(git_dir, spec["commit"], f"{spec['file']}/fontinfo.plist")
    (package / "fontinfo.plist").write_text(_cut(info, every - set(keep)), encoding="utf-8")
    (package / "order.plist").write_text("(\n" + ",\n".join(keep) + "\n)\n", encoding="utf-8")
    listing = subprocess.run(["git", f"--git-dir={git_dir}", "ls-tree", "--name-only", spec["commit"],
                              f"{spec['file']}/glyphs/"], check=True, capture_output=True, text=True).stdout.split()
    for path in listing:
        text = _git(git_dir, spec["commit"], path)
        name = re.search(r"^glyphname = (.+);$", text, flags=re.MULTILINE).group(1).strip('"')
        if name in keep:
            (package / "glyphs" / Path(path).name).write_text(text, encoding="utf-8")


def convert_source_code_pro(folder: Path) -> None:
    """Source Code Pro's cut designspace (tests/data/source-code-pro) as glyphsLib converts it to Glyphs."""
    import glyphsLib
    import ufoLib2
    from fontTools.designspaceLib import DesignSpaceDocument

    document = DesignSpaceDocument.fromfile(next((HERE / "source-code-pro").rglob("*.designspace")))
    document.sources = [source for source in document.sources if source.layerName is None]
    for source in document.sources:
        source.font = ufoLib2.Font.open(source.path)
        source.font.features.text = ""  # its includes reach files outside the UFOs
    font = glyphsLib.to_glyphs(document, ufo_module=ufoLib2)
    font.save(folder / "SourceCodePro.glyphs")


def main(argv: list[str]) -> None:
    name = argv[0]
    folder = HERE / ("source-code-pro-glyphs" if name == "source-code-pro-glyphs" else name)
    folder.mkdir(exist_ok=True)
    if name == "source-code-pro-glyphs":
        convert_source_code_pro(folder)
        return
    spec = SOURCES[name]
    git_dir = Path(argv[1])
    (folder / "OFL.txt").write_text(_git(git_dir, spec["commit"], "OFL.txt"), encoding="utf-8")
    if spec["file"].endswith(".glyphspackage"):
        cut_package(git_dir, spec, folder)
    else:
        cut_file(git_dir, spec, folder)


if __name__ == "__main__":
    main(sys.argv[1:])
