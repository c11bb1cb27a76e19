"""Mutations of the sample fonts and of glyph SVGs: each takes a seeded ``random.Random`` and returns a description.

Three families:

* **sfnt** mutations work on a binary font's bytes through its table directory (:class:`Sfnt`): drop,
  duplicate, truncate or swap tables, corrupt offsets, lengths and counts, flip bytes inside a table
  or anywhere. They make the damage a parser meets first.
* **semantic** mutations load the font with fontTools, break one thing a valid-looking font can get
  wrong (a composite cycle, a deep component chain, swapped glyph data, a LangSys feature index past
  the end, undecodable name bytes, ``unitsPerEm`` 0, a CFF charstring that faults, ``B`` mapped to
  ``.notdef``) and save it, so the damage survives the table-level checks and reaches the glyph code.
* **UFO** mutations edit a copy of the sample UFO's XML text (NaN-ish numbers, cycles, missing files,
  garbage plists), and **SVG** mutations produce outlines ``add`` must refuse or draw correctly.
"""

from __future__ import annotations

import random
import re
import shutil
import struct
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

from fontTools.ttLib import TTFont

# sfnt: table directory level


@dataclass
class Sfnt:
    """A binary font as its header and ordered ``(tag, data)`` tables; :meth:`build` lays it out again."""

    version: bytes
    tables: list[tuple[bytes, bytes]] = field(default_factory=list)

    @classmethod
    def parse(cls, data: bytes) -> Sfnt:
        version, count = data[:4], struct.unpack(">H", data[4:6])[0]
        tables = []
        for index in range(count):
            tag, _, offset, length = struct.unpack(">4sIII", data[12 + 16 * index : 28 + 16 * index])
            tables.append((tag, data[offset : offset + length]))
        return cls(version, tables)

    def build(self, count: int | None = None) -> bytes:
        count = len(self.tables) if count is None else count
        header = self.version + struct.pack(">HHHH", count, 16, 0, 0)
        offset = 12 + 16 * len(self.tables)
        directory, blobs = b"", b""
        for tag, data in self.tables:
            directory += struct.pack(">4sIII", tag, 0, offset + len(blobs), len(data))
            blobs += data + b"\0" * (-len(data) % 4)
        return header + directory + blobs

    def index(self, rng: random.Random, prefer: tuple[bytes, ...] = ()) -> int:
        """A table to damage; tags in ``prefer`` are chosen half of the time when present."""
        preferred = [i for i, (tag, _) in enumerate(self.tables) if tag in prefer]
        if preferred and rng.random() < 0.5:
            return rng.choice(preferred)
        return rng.randrange(len(self.tables))


IMPORTANT = (b"head", b"hhea", b"hmtx", b"maxp", b"cmap", b"glyf", b"loca", b"CFF ", b"GSUB", b"GPOS", b"name", b"post")


def _flip(rng: random.Random, data: bytes, flips: int) -> bytes:
    array = bytearray(data)
    for _ in range(flips if array else 0):
        array[rng.randrange(len(array))] ^= 1 << rng.randrange(8)
    return bytes(array)


def flip_anywhere(rng: random.Random, data: bytes) -> tuple[bytes, str]:
    flips = rng.choice([1, 2, 5, 20, 100])
    return _flip(rng, data, flips), f"{flips} random bit flips"


def flip_in_table(rng: random.Random, data: bytes) -> tuple[bytes, str]:
    sfnt = Sfnt.parse(data)
    i = sfnt.index(rng, IMPORTANT)
    tag, table = sfnt.tables[i]
    flips = rng.choice([1, 3, 10])
    sfnt.tables[i] = (tag, _flip(rng, table, flips))
    return sfnt.build(), f"{flips} bit flips in {tag.decode('latin-1')}"


def drop_table(rng: random.Random, data: bytes) -> tuple[bytes, str]:
    sfnt = Sfnt.parse(data)
    tag, _ = sfnt.tables.pop(sfnt.index(rng, IMPORTANT))
    return sfnt.build(), f"table {tag.decode('latin-1')} dropped"


def duplicate_table(rng: random.Random, data: bytes) -> tuple[bytes, str]:
    sfnt = Sfnt.parse(data)
    i = sfnt.index(rng, IMPORTANT)
    tag, table = sfnt.tables[i]
    other = sfnt.tables[rng.randrange(len(sfnt.tables))][1] if rng.random() < 0.5 else table
    sfnt.tables.insert(i + 1, (tag, other))
    return sfnt.build(), f"table {tag.decode('latin-1')} listed twice"


def truncate_table(rng: random.Random, data: bytes) -> tuple[bytes, str]:
    sfnt = Sfnt.parse(data)
    i = sfnt.index(rng, IMPORTANT)
    tag, table = sfnt.tables[i]
    keep = rng.randrange(len(table)) if table else 0
    sfnt.tables[i] = (tag, table[:keep])
    return sfnt.build(), f"table {tag.decode('latin-1')} cut to {keep} of {len(table)} bytes"


def truncate_file(rng: random.Random, data: bytes) -> tuple[bytes, str]:
    keep = rng.randrange(len(data))
    return data[:keep], f"file cut to {keep} of {len(data)} bytes"


def swap_tables(rng: random.Random, data: bytes) -> tuple[bytes, str]:
    sfnt = Sfnt.parse(data)
    i, j = sfnt.index(rng, IMPORTANT), sfnt.index(rng, IMPORTANT)
    (tag_i, data_i), (tag_j, data_j) = sfnt.tables[i], sfnt.tables[j]
    sfnt.tables[i], sfnt.tables[j] = (tag_i, data_j), (tag_j, data_i)
    return sfnt.build(), f"data of {tag_i.decode('latin-1')} and {tag_j.decode('latin-1')} swapped"


def corrupt_directory(rng: random.Random, data: bytes) -> tuple[bytes, str]:
    """An offset or length in the table directory pointed past the end or into another table."""
    count = struct.unpack(">H", data[4:6])[0]
    entry = 12 + 16 * rng.randrange(count)
    field_offset, name = rng.choice([(8, "offset"), (12, "length")])
    value = rng.choice([0, 1, len(data) - 2, len(data) + 1000, 0xFFFFFFFF, rng.randrange(len(data))])
    array = bytearray(data)
    array[entry + field_offset : entry + field_offset + 4] = struct.pack(">I", value & 0xFFFFFFFF)
    return bytes(array), f"{data[entry:entry + 4].decode('latin-1')} {name} set to {value}"


COUNTS = {
    b"maxp": [(4, "numGlyphs")],
    b"hhea": [(34, "numberOfHMetrics")],
    b"name": [(2, "count"), (4, "storageOffset")],
    b"cmap": [(2, "numTables")],
    b"head": [(18, "unitsPerEm"), (50, "indexToLocFormat")],
    b"post": [(32, "numGlyphs (format 2)")],
    b"GSUB": [(4, "ScriptList offset"), (6, "FeatureList offset"), (8, "LookupList offset")],
    b"GPOS": [(4, "ScriptList offset"), (6, "FeatureList offset"), (8, "LookupList offset")],
    b"GDEF": [(4, "GlyphClassDef offset")],
    b"OS/2": [(0, "version")],
    b"CFF ": [(2, "hdrSize"), (3, "offSize")],
}


def change_count(rng: random.Random, data: bytes) -> tuple[bytes, str]:
    """A 16-bit count or offset inside a table set to an edge value; or the table count itself."""
    sfnt = Sfnt.parse(data)
    candidates = [(i, offset, name) for i, (tag, _) in enumerate(sfnt.tables) for offset, name in COUNTS.get(tag, [])]
    value = rng.choice([0, 1, 2, 0x7FFF, 0xFFFF, rng.randrange(0x10000)])
    if rng.random() < 0.15 or not candidates:
        count = rng.choice([0, 1, len(sfnt.tables) + 3])
        return sfnt.build(count=count), f"numTables set to {count}"
    i, offset, name = rng.choice(candidates)
    tag, table = sfnt.tables[i]
    if offset + 2 > len(table):
        return sfnt.build(), "nothing (table too short)"
    if tag == b"CFF ":
        table = table[:offset] + bytes([value & 0xFF]) + table[offset + 1 :]
    else:
        table = table[:offset] + struct.pack(">H", value) + table[offset + 2 :]
    sfnt.tables[i] = (tag, table)
    return sfnt.build(), f"{tag.decode('latin-1')}.{name} set to {value}"


SFNT_MUTATIONS: list[Callable[[random.Random, bytes], tuple[bytes, str]]] = [
    flip_anywhere, flip_in_table, drop_table, duplicate_table, truncate_table, truncate_file,
    swap_tables, corrupt_directory, change_count,
]

# semantic: fontTools level


def _base_glyph(font: TTFont) -> str:
    return font.getBestCmap()[ord("B")]


def _composite(target: str, dx: int):
    """A glyf composite glyph of one component; bounds given, as bounding boxes are not recomputed on save."""
    from fontTools.ttLib.tables._g_l_y_f import Glyph, GlyphComponent

    component = GlyphComponent()
    component.glyphName, component.x, component.y, component.flags = target, dx, 0, 0
    glyph = Glyph()
    glyph.numberOfContours, glyph.components = -1, [component]
    glyph.xMin, glyph.yMin, glyph.xMax, glyph.yMax = 0, 0, 500, 700
    return glyph


def _chain(rng: random.Random, font: TTFont, length: int) -> list[str]:
    """B followed by ``length`` other glyphs picked at random: the links a component mutation rewires."""
    base = _base_glyph(font)
    others = [name for name in font.getGlyphOrder()[1:] if name != base]
    return [base] + rng.sample(others, min(length, len(others)))


def composite_cycle(rng: random.Random, font: TTFont) -> str:
    """B (or a glyph B uses) refers, through components, back to itself."""
    if "glyf" in font:
        glyf = font["glyf"]
        chain = _chain(rng, font, rng.choice([0, 1, 3]))
        for name, target in zip(chain, chain[1:] + chain[:1]):
            glyf[name] = _composite(target, 0)
        return f"composite cycle {' -> '.join(chain + chain[:1])}"
    # CFF has no components but seac accents; an endchar seac whose base is the glyph itself.
    return cff_fault(rng, font, program=[0, 0, 0, 66, 66, "endchar"], label="seac naming B itself")


def deep_chain(rng: random.Random, font: TTFont) -> str:
    if "glyf" not in font:
        return swap_glyph_data(rng, font)
    glyf = font["glyf"]
    chain = _chain(rng, font, rng.choice([40, 200, 600]))
    for name, target in zip(chain, chain[1:]):
        glyf[name] = _composite(target, 1)
    return f"component chain {len(chain)} deep from {chain[0]}"


def component_bomb(rng: random.Random, font: TTFont) -> str:
    """B uses a glyph twice that uses the next twice, and so on: 2**levels copies if expanded."""
    if "glyf" not in font:
        return cff_fault(rng, font)
    glyf = font["glyf"]
    levels = rng.choice([12, 20, 30])
    chain = _chain(rng, font, levels)
    for name, target in zip(chain, chain[1:]):
        glyph = _composite(target, 0)
        twin = _composite(target, 10).components[0]
        glyph.components.append(twin)
        glyf[name] = glyph
    return f"component bomb {levels} levels deep from {chain[0]}"


def swap_glyph_data(rng: random.Random, font: TTFont) -> str:
    base = _base_glyph(font)
    other = rng.choice(font.getGlyphOrder())
    if "glyf" in font:
        glyf = font["glyf"]
        glyf[base], glyf[other] = glyf[other], glyf[base]
    else:
        strings = font["CFF "].cff.topDictIndex[0].CharStrings
        strings[base], strings[other] = strings[other], strings[base]
    return f"glyph data of {base} and {other} swapped"


def break_langsys(rng: random.Random, font: TTFont) -> str:
    tag = rng.choice([t for t in ("GSUB", "GPOS") if t in font])
    table = font[tag].table
    systems = [record.Script.DefaultLangSys for record in table.ScriptList.ScriptRecord if record.Script.DefaultLangSys]
    systems += [lang.LangSys for record in table.ScriptList.ScriptRecord for lang in record.Script.LangSysRecord]
    system = rng.choice(systems)
    bad = rng.choice([table.FeatureList.FeatureCount, table.FeatureList.FeatureCount + 7, 0xFFFE])
    if rng.random() < 0.3:
        system.ReqFeatureIndex = bad
        return f"{tag} LangSys ReqFeatureIndex {bad} of {table.FeatureList.FeatureCount}"
    system.FeatureIndex = list(system.FeatureIndex) + [bad]
    system.FeatureCount = len(system.FeatureIndex)
    if rng.random() < 0.3:
        feature = rng.choice(table.FeatureList.FeatureRecord).Feature
        feature.LookupListIndex = list(feature.LookupListIndex) + [table.LookupList.LookupCount + 3]
        feature.LookupCount = len(feature.LookupListIndex)
    return f"{tag} LangSys FeatureIndex {bad} of {table.FeatureList.FeatureCount}"


def bad_name_bytes(rng: random.Random, font: TTFont) -> str:
    name = font["name"]
    records = [r for r in name.names if r.nameID in (1, 2, 4, 6, 16, 17)]
    record = rng.choice(records)
    garbage = rng.choice([b"\xd8\x00", b"\x00", b"\xff\xfe\xff", bytes(rng.randrange(256) for _ in range(9)), b""])
    record.string = garbage
    return f"name ID {record.nameID} (platform {record.platformID}) bytes {garbage!r}"


def units_per_em(rng: random.Random, font: TTFont) -> str:
    value = rng.choice([0, 1, 15, 16385, 65535])
    font["head"].unitsPerEm = value
    return f"unitsPerEm {value}"


def odd_advance(rng: random.Random, font: TTFont) -> str:
    base = _base_glyph(font)
    advance = rng.choice([0, 1, 65535])
    font["hmtx"][base] = (advance, font["hmtx"][base][1])
    return f"advance of {base} set to {advance}"


def cff_fault(rng: random.Random, font: TTFont, program: list | None = None, label: str | None = None) -> str:
    """B's charstring replaced by one that faults: a stack underflow, a missing subroutine, garbage."""
    if "CFF " not in font:
        return bad_name_bytes(rng, font)
    from fontTools.misc.psCharStrings import T2CharString

    base = _base_glyph(font)
    strings = font["CFF "].cff.topDictIndex[0].CharStrings
    old = strings[base]
    if program is None:
        label, program = rng.choice([
            ("stack underflow", ["rlineto", "endchar"]),
            ("call of a missing subroutine", [9999, "callsubr", "endchar"]),
            ("no endchar", [10, 10, "rmoveto", 20, 20, "rlineto"]),
            ("huge numbers", [32000, 32000, "rmoveto", 32000, 32000, "rlineto", 32000, 32000, "rlineto", "endchar"]),
        ])
    strings[base] = T2CharString(program=program, private=old.private, globalSubrs=old.globalSubrs)
    return f"CFF charstring of {base}: {label}"


def cmap_to_notdef(rng: random.Random, font: TTFont) -> str:
    for subtable in font["cmap"].tables:
        if ord("B") in subtable.cmap:
            subtable.cmap[ord("B")] = ".notdef"
    return "B mapped to .notdef"


SEMANTIC_MUTATIONS: list[Callable[[random.Random, TTFont], str]] = [
    composite_cycle, deep_chain, component_bomb, swap_glyph_data, break_langsys, bad_name_bytes, units_per_em, odd_advance,
    cff_fault, cmap_to_notdef,
]

# UFO: text level on a copy


def _edit(path: Path, pattern: str, replacement: str, count: int = 1) -> bool:
    text = path.read_text(encoding="utf-8")
    edited = re.sub(pattern, replacement, text, count=count)
    path.write_text(edited, encoding="utf-8")
    return edited != text


def ufo_units_per_em(rng: random.Random, ufo: Path) -> str:
    value = rng.choice(["<integer>0</integer>", "<real>nan</real>", "<integer>-1000</integer>", "<string>big</string>",
                        "<real>1e309</real>"])
    _edit(ufo / "fontinfo.plist", r"(<key>unitsPerEm</key>\s*)<[^/]+/?[^>]*>[^<]*</\w+>", r"\g<1>" + value)
    return f"fontinfo unitsPerEm {value}"


NUMBERS = ["nan", "inf", "-inf", "1e309", "1e300", "abc", "", "99999999999999999999"]


def ufo_glif_numbers(rng: random.Random, ufo: Path) -> str:
    glif = ufo / "glyphs" / "B_.glif"
    value = rng.choice(NUMBERS)
    where = rng.choice(["advance", "point x", "point y", "anchor"])
    if where == "advance":
        _edit(glif, r'<advance width="[^"]*"', f'<advance width="{value}"')
    elif where == "anchor":
        _edit(glif, r'<anchor x="[^"]*"', f'<anchor x="{value}"')
    else:
        attribute = where[-1]
        _edit(glif, rf'(<point[^>]*?\b{attribute}=)"[^"]*"', rf'\g<1>"{value}"', count=rng.choice([1, 0]))
    return f"B.glif {where} = {value!r}"


def ufo_component_cycle(rng: random.Random, ufo: Path) -> str:
    glyphs = ufo / "glyphs"
    if rng.random() < 0.5:
        _edit(glyphs / "B_.glif", r"<outline>", '<outline>\n    <component base="B"/>')
        return "B.glif uses itself as a component"
    _edit(glyphs / "B_.glif", r"<outline>", '<outline>\n    <component base="A"/>')
    _edit(glyphs / "A_.glif", r"<outline>", '<outline>\n    <component base="B"/>')
    return "B.glif and A.glif use each other"


def ufo_component_bomb(rng: random.Random, ufo: Path) -> str:
    """B uses A twice, A uses C twice, ... down 24 levels of glyphs that each draw their child twice."""
    glyphs = ufo / "glyphs"
    files = sorted(p for p in glyphs.glob("*.glif") if p.name != "B_.glif")[:24]
    chain = [glyphs / "B_.glif"] + files
    for glif, child in zip(chain, chain[1:]):
        child_name = re.search(r'<glyph name="([^"]+)"', child.read_text()).group(1)
        twice = f'<component base="{child_name}"/><component base="{child_name}" xOffset="10"/>'
        text = re.sub(r"<outline>.*</outline>", f"<outline>{twice}</outline>", glif.read_text(), flags=re.S)
        glif.write_text(text if "<outline>" in text else text.replace("</glyph>", f"<outline>{twice}</outline></glyph>"))
    return f"component bomb {len(chain) - 1} levels deep from B"


def ufo_missing_component(rng: random.Random, ufo: Path) -> str:
    _edit(ufo / "glyphs" / "B_.glif", r"<outline>", '<outline>\n    <component base="nothere"/>')
    return "B.glif uses a glyph that does not exist"


def ufo_broken_xml(rng: random.Random, ufo: Path) -> str:
    target = rng.choice(["glyphs/B_.glif", "glyphs/contents.plist", "fontinfo.plist", "lib.plist", "groups.plist",
                         "kerning.plist", "metainfo.plist", "layercontents.plist"])
    path = ufo / target
    data = path.read_bytes()
    if rng.random() < 0.5:
        path.write_bytes(data[: rng.randrange(len(data))])
        return f"{target} truncated"
    path.write_bytes(_flip(rng, data, rng.choice([1, 4, 16])))
    return f"{target} bit flips"


def ufo_plist_types(rng: random.Random, ufo: Path) -> str:
    target, pattern, value = rng.choice([
        ("lib.plist", r"(<key>public\.glyphOrder</key>\s*)<array>", r"\g<1><string>B</string><array>"),
        ("groups.plist", r"<array>", "<string>notalist</string><array>"),
        ("kerning.plist", r"<integer>(-?\d+)</integer>", "<real>nan</real>"),
        ("kerning.plist", r"<integer>(-?\d+)</integer>", "<string>far</string>"),
        ("metainfo.plist", r"<integer>3</integer>", "<integer>99</integer>"),
        ("fontinfo.plist", r"(<key>ascender</key>\s*)<integer>-?\d+</integer>", r"\g<1><real>nan</real>"),
        ("fontinfo.plist", r"(<key>familyName</key>\s*)<string>[^<]*</string>", r"\g<1><integer>7</integer>"),
    ])
    changed = _edit(ufo / target, pattern, value)
    return f"{target}: {value}" + ("" if changed else " (no match)")


def ufo_features(rng: random.Random, ufo: Path) -> str:
    text = rng.choice(["feature liga { sub f i by fi } liga;", "include(/etc/passwd);", "languagesystem DFLT dflt;\n" * 3,
                       "feature ss01 { sub B by nothere; } ss01;", "\x00\xff garbage {{{"])
    (ufo / "features.fea").write_text(text, encoding="utf-8", errors="surrogateescape")
    return f"features.fea = {text[:30]!r}"


def ufo_missing_file(rng: random.Random, ufo: Path) -> str:
    target = rng.choice(["glyphs/B_.glif", "glyphs/contents.plist", "fontinfo.plist", "metainfo.plist", "layercontents.plist"])
    (ufo / target).unlink()
    return f"{target} deleted"


UFO_MUTATIONS: list[Callable[[random.Random, Path], str]] = [
    ufo_units_per_em, ufo_glif_numbers, ufo_component_cycle, ufo_component_bomb, ufo_missing_component, ufo_broken_xml, ufo_plist_types,
    ufo_features, ufo_missing_file,
]

# SVG outlines


def _svg(body: str, head: str = "") -> str:
    return f'<?xml version="1.0"?>{head}<svg xmlns="http://www.w3.org/2000/svg" viewBox="0 0 600 1000">{body}</svg>'


BOWTIE = "<path d='M100 100 L500 700 L500 100 L100 700 Z'/>"


def svg_mutant(rng: random.Random, valid: str) -> tuple[str, str]:
    """A malformed, hostile or merely unusual glyph SVG, from ``valid`` (a real glyph's SVG) or from scratch."""
    body = re.search(r"<path[^>]*/>", valid).group(0)
    with_id = body.replace("<path", "<path id='p'")
    choices: list[tuple[str, Callable[[], str]]] = [
        ("<use>", lambda: _svg(f"<defs>{with_id}</defs><use href='#p'/>")),
        ("<text>", lambda: _svg("<text x='10' y='700' font-size='800'>B</text>")),
        ("<style>", lambda: _svg(f"<style>path {{ transform: scale(2) }}</style>{body}")),
        ("style transform", lambda: _svg(body.replace("<path", "<path style='transform: rotate(30deg)'"))),
        ("inkscape style", lambda: _svg(body.replace("<path", "<path style='fill:#000000;stroke:none'"))),
        ("huge arc", lambda: _svg(f"<path d='M100 100 A{rng.choice(['1e300', '1e308', '1e-300'])} 1e300 0 1 1 500 600 L100 600 Z'/>")),
        ("nested groups", lambda: _svg("<g>" * 5000 + body + "</g>" * 5000)),
        ("NaN number", lambda: _svg(body.replace(" ", " nan ", 1))),
        ("overflowing number", lambda: _svg(body.replace("M", "M1e400 ", 1))),
        ("far coordinates", lambda: _svg(f"<g transform='scale({rng.choice(['1e6', '1e300', '-1e30'])})'>{body}</g>")),
        ("bow-tie", lambda: _svg(BOWTIE)),
        ("bit flips", lambda: _flip(rng, valid.encode(), rng.choice([1, 5, 30])).decode("latin-1")),
        ("truncated", lambda: valid[: rng.randrange(len(valid))]),
        ("entity bomb", lambda: _svg("&c;", "<!DOCTYPE svg [<!ENTITY a 'aaaaaaaaaa'><!ENTITY b '&a;&a;&a;&a;&a;&a;&a;&a;&a;&a;'>"
                                            "<!ENTITY c '&b;&b;&b;&b;&b;&b;&b;&b;&b;&b;'>]>")),
        ("external entity", lambda: _svg("&x;", "<!DOCTYPE svg [<!ENTITY x SYSTEM 'file:///etc/passwd'>]>")),
        ("too many points", lambda: _svg("<path d='M0 0 " + " ".join(f"L{i % 600} {(i * 7) % 900}" for i in range(70000)) + " Z'/>")),
        ("only moves", lambda: _svg("<path d='M0 0 M10 10 M20 20'/>")),
        ("hidden", lambda: _svg(f"<g display='none'>{body}</g>")),
        ("empty", lambda: ""),
        ("bad transform", lambda: _svg(f"<g transform='rotate(1 2)'>{body}</g>")),
        ("zero-size shapes", lambda: _svg("<rect width='0' height='0'/><circle r='0'/><ellipse rx='-5' ry='3'/>")),
        ("image", lambda: _svg("<image href='data:image/png;base64,AAAA' width='10' height='10'/>")),
    ]
    label, make = rng.choice(choices)
    return make(), f"SVG {label}"


def copy_ufo(source: Path, target: Path) -> Path:
    shutil.copytree(source, target)
    return target
