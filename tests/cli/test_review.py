"""``wai-font review``: the page in a real headless Chromium, and what the server lets through (issue 21, item 4).

Chromium is driven over the DevTools protocol on a pipe (``--remote-debugging-pipe``: JSON messages
ended by a NUL byte, commands on the child's fd 3, answers on its fd 4), so no driver or network is needed.
"""

from __future__ import annotations

import http.client
import json
import os
import select
import shutil
import subprocess
import sys
import time
from pathlib import Path

import pytest

from tests.fontio.binary.test_editing import shaped, with_candidates

CHROMIUM = shutil.which("chromium") or "/usr/bin/chromium"


class DevTools:
    """A headless Chromium and its DevTools protocol over a pipe."""

    def __init__(self, profile: Path) -> None:
        to_child, self._write = os.pipe()
        self._read, from_child = os.pipe()

        def pipes_at_3_and_4() -> None:
            # os.pipe's ends are not inherited (PEP 446); dup2 makes inherited copies at 3 and 4 only.
            inbound, outbound = os.dup(to_child), os.dup(from_child)
            os.dup2(inbound, 3)
            os.dup2(outbound, 4)

        self.process = subprocess.Popen(
            [CHROMIUM, "--headless", "--no-sandbox", "--disable-gpu", "--remote-debugging-pipe", "--no-first-run",
             "--disable-background-networking", "--disable-component-update", "--disable-extensions",
             f"--user-data-dir={profile}", "--window-size=1200,900", "about:blank"],
            close_fds=False, preexec_fn=pipes_at_3_and_4,  # noqa: PLW1509 (no threads run in this process)
            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        os.close(to_child)
        os.close(from_child)
        self._buffer = b""
        self._next = 0
        self.session: str | None = None

    def call(self, method: str, params: dict | None = None, timeout: float = 60) -> dict:
        self._next += 1
        message = {"id": self._next, "method": method, "params": params or {}}
        if self.session is not None:
            message["sessionId"] = self.session
        os.write(self._write, json.dumps(message).encode() + b"\0")
        deadline = time.monotonic() + timeout
        while True:
            while b"\0" in self._buffer:
                raw, self._buffer = self._buffer.split(b"\0", 1)
                answer = json.loads(raw)
                if answer.get("id") == self._next:
                    if "error" in answer:
                        raise RuntimeError(f"{method}: {answer['error']}")
                    return answer.get("result", {})
            ready, _, _ = select.select([self._read], [], [], max(0.0, deadline - time.monotonic()))
            if not ready:
                raise TimeoutError(method)
            chunk = os.read(self._read, 1 << 16)
            if not chunk:
                raise RuntimeError(f"{method}: Chromium closed the DevTools pipe (exit status {self.process.poll()})")
            self._buffer += chunk

    def open(self, url: str) -> None:
        target = self.call("Target.createTarget", {"url": url})["targetId"]
        self.session = self.call("Target.attachToTarget", {"targetId": target, "flatten": True})["sessionId"]

    def evaluate(self, expression: str) -> object:
        result = self.call("Runtime.evaluate", {"expression": expression, "awaitPromise": True, "returnByValue": True})
        return result["result"].get("value")

    def wait_for(self, expression: str, timeout: float = 60) -> object:
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            value = self.evaluate(expression)
            if value:
                return value
            time.sleep(0.1)
        raise TimeoutError(expression)

    def click(self, selector: str) -> None:
        """A real mouse click at the middle of the element (scrolled into view first)."""
        box = self.evaluate(f"(() => {{ const e = document.querySelector({json.dumps(selector)}); e.scrollIntoView();"
                            " const r = e.getBoundingClientRect(); return [r.x + r.width / 2, r.y + r.height / 2]; })()")
        for kind in ("mousePressed", "mouseReleased"):
            self.call("Input.dispatchMouseEvent", {"type": kind, "x": box[0], "y": box[1], "button": "left",
                                                   "clickCount": 1})

    def close(self) -> None:
        self.process.kill()
        self.process.wait(timeout=30)
        os.close(self._write)
        os.close(self._read)


@pytest.fixture
def serving(quicksand: Path, tmp_path: Path):
    """``wai-font review`` of Quicksand with three candidates of B, saving to ``out.ttf``: (process, url, out)."""
    font = with_candidates(quicksand, tmp_path / "Bear.ttf")
    out = tmp_path / "out.ttf"
    process = subprocess.Popen([sys.executable, "-m", "wai_font", "review", str(font), "-o", str(out)],
                               stdout=subprocess.PIPE, text=True, cwd=tmp_path)
    line = process.stdout.readline()
    url = next(word for word in line.split() if word.startswith("http://127.0.0.1:"))
    yield process, url, out
    process.terminate()
    process.wait(timeout=30)


@pytest.mark.skipif(not Path(CHROMIUM).exists(), reason="Debian chromium is not installed (apt-get install chromium)")
def test_clicking_candidate_2_of_b_and_saving_makes_ss01_give_it(serving, tmp_path):
    process, url, out = serving
    browser = DevTools(tmp_path / "profile")
    try:
        browser.open(url)
        browser.wait_for("document.readyState === 'complete' && !!document.querySelector('#g0c2')")
        assert browser.evaluate("document.fonts.ready.then(() => document.fonts.check('64px WaiReview'))") is True
        assert browser.evaluate("[...document.fonts].every(face => face.status === 'loaded')") is True
        # Three candidates, each at the default only (Quicksand is static), the chosen one marked first.
        assert browser.evaluate("document.querySelectorAll('.candidate').length") == 3
        assert browser.evaluate("document.querySelector('.candidate.first').id") == "g0c1"
        browser.click("#g0c2")
        assert browser.evaluate("document.querySelector('#g0c2').classList.contains('chosen')") is True
        browser.click("#save")
        assert browser.wait_for("document.body.dataset.saved") == "yes"
        assert "chose B.bear.2" in browser.evaluate("document.getElementById('status').textContent")
    finally:
        browser.close()
    assert shaped(out, "B", {"ss01": True}) == ["B.bear.2"]
    assert [shaped(out, "B", {"salt": value})[0] for value in (1, 2, 3)] == ["B.bear.2", "B.bear", "B.bear.3"]
    assert process.poll() is None


def _request(url: str, method: str, path: str, body: bytes | None = None, host: str | None = None) -> int:
    address = url.split("/")[2]
    connection = http.client.HTTPConnection(address, timeout=30)
    headers = {"Host": host or address, "Content-Type": "application/json"}
    connection.request(method, path, body=body, headers=headers)
    status = connection.getresponse().status
    connection.close()
    return status


def test_what_the_page_sends_never_reaches_the_filesystem_but_the_font_under_review(serving, tmp_path):
    process, url, out = serving
    token = url.split("/")[3]
    before = sorted(tmp_path.rglob("*"))
    hostile = [{"concept": "../../../tmp/evil", "glyph": "B", "candidate": 2},
               {"concept": "bear", "glyph": "/etc/passwd", "drop": True},
               {"concept": "bear", "glyph": "B", "candidate": "../../x"},
               {"concept": "bear", "glyph": "B", "candidate": 9}]
    for change in hostile:
        assert _request(url, "POST", f"/{token}/save", json.dumps({"changes": [change]}).encode()) == 400
    assert _request(url, "POST", f"/{token}/save", b"not json") == 400
    assert _request(url, "GET", f"/{token}/../../etc/passwd") == 404
    assert _request(url, "GET", "/") == 404
    assert _request(url, "GET", f"/{'x' * len(token)}/") == 404
    # Another site's page reaching the port through a name of its own (DNS rebinding) gets nothing.
    assert _request(url, "GET", f"/{token}/", host="attacker.example:80") == 404
    assert _request(url, "GET", f"/{token}/") == 200
    assert sorted(tmp_path.rglob("*")) == before and not out.exists()
    good = {"changes": [{"concept": "bear", "glyph": "B", "drop": True}]}
    assert _request(url, "POST", f"/{token}/save", json.dumps(good).encode()) == 200
    assert sorted(tmp_path.rglob("*")) == sorted([*before, out])
    assert shaped(out, "B", {"ss01": True}) == ["B"]
    assert process.poll() is None


def test_review_of_a_font_without_alternates_is_one_error_line(quicksand):
    result = subprocess.run([sys.executable, "-m", "wai_font", "review", str(quicksand)], capture_output=True, text=True,
                            timeout=120, check=False)
    assert result.returncode != 0
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1 and "holds no alternates wai-font added" in lines[0]


def test_a_variable_font_is_shown_at_both_ends_of_every_axis(inter_vf, tmp_path):
    from wai_font.review import ReviewState, review_page

    font = with_candidates(inter_vf, tmp_path / "InterBear.ttf")
    page = review_page(ReviewState(source=font, output=tmp_path / "out.ttf"), "token")
    for caption in ("default", "wght 100", "wght 900"):
        # Once per candidate: three of them.
        assert page.count(f'<span class="where">{caption}</span>') == 3, caption
    assert "font-variation-settings: &quot;wght&quot; 900" in page
    # Inter's own salt leaves B alone, so its candidates are salt 2, 3 and 4.
    assert [f"&quot;salt&quot; {value}" in page for value in (2, 3, 4)] == [True, True, True]


def test_the_page_shows_each_candidates_scores_from_the_builds_report(quicksand, tmp_path):
    from wai_font.review import ReviewState, report_scores, review_page

    font = with_candidates(quicksand, tmp_path / "Bear.ttf")
    candidates = [{"alternate": name, "salt": rank, "scores": {"legibility": score, "style_4way": 0.5}}
                  for rank, (name, score) in enumerate([("B.bear", 0.91), ("B.bear.2", 0.72), ("B.bear.3", 0.64)], 1)]
    (tmp_path / "Bear.report.json").write_text(json.dumps({"glyphs": {"B": {"candidates": candidates}}}))
    page = review_page(ReviewState(source=font, output=tmp_path / "out.ttf", scores=report_scores(font)), "token")
    for name, score in (("B.bear", "0.910"), ("B.bear.2", "0.720"), ("B.bear.3", "0.640")):
        assert f"{name} &middot; salt" in page and f"legibility {score}" in page
