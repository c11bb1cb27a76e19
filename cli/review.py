"""``wai-font review``: a local page to choose each glyph's candidate and drop alternates, then save.

The page runs on this machine only (127.0.0.1, a random token in its address) and needs no network;
saving calls what ``wai-font choose`` and ``wai-font remove`` call and writes the font atomically
(:mod:`wai_font.review`). The command serves until Ctrl-C.
"""

from __future__ import annotations

from pathlib import Path

import click

from wai_font_cli.edit_options import edit_options


@click.command()
@click.argument("font", type=click.Path(path_type=Path))
@click.option("--port", type=click.IntRange(min=0, max=65535), default=0, show_default=True,
              help="Port on 127.0.0.1 (0: a free one).")
@click.option("--open", "open_browser", is_flag=True, help="Open the page in the default browser.")
@edit_options("reviewed")
def review(font: Path, port: int, open_browser: bool, output: Path | None, in_place: bool, force: bool,
           face: int | None, include_root: Path | None) -> None:
    """Serve a page showing every candidate of FONT's concepts; clicking chooses, "drop" removes, "save" writes.

    Saves go to -o OUT, else FONT_STEM-reviewed.EXT beside FONT; --in-place saves into FONT itself.
    """
    from wai_font.fontio import open_font
    from wai_font.fontio.editing import candidate_groups, check_editable, default_edit_path, edit_output
    from wai_font.review import ReviewServer, ReviewState, report_scores

    source = open_font(font, face, include_root)
    candidate_groups(source)  # refuses a font without wai-font alternates before serving
    check_editable(source)
    target = edit_output(source, output, default_edit_path(source, None, "reviewed"), in_place=in_place, force=force)
    state = ReviewState(source=Path(font), output=target, face=face, include_root=include_root,
                        scores=report_scores(Path(font)))
    server = ReviewServer(state, port)
    click.echo(f"review {font} at {server.url}  (saves write {target}; Ctrl-C stops)")
    if open_browser:
        import webbrowser

        webbrowser.open(server.url)
    try:
        server.serve_forever()
    except KeyboardInterrupt:
        click.echo("stopped")
    finally:
        server.server_close()
