"""The built book in a real browser: every page loads offline with a clean console.

Run after building the book (``jupyter-book build book``) with
``pytest -m browser``; the default ``pytest`` run deselects these tests (see
``pyproject.toml``). They need Playwright for Python and a Chromium
executable (Debian's ``chromium`` package; Playwright never downloads a
browser here) and skip, saying which is missing, without them.

The book is served from a local HTTP server (the search page fetches its
index, which ``file://`` may block); every request to any other host is
refused and fails the test, so the book is checked to work offline. Set
``REFLEXLITE_SCREENSHOTS=DIR`` to keep a full-page screenshot of every page.

Environment: ``REFLEXLITE_BOOK_HTML`` (default ``book/_build/html``),
``REFLEXLITE_CHROMIUM`` (default ``/usr/bin/chromium``, else ``chromium`` on
PATH) and ``REFLEXLITE_REQUIRE_BROWSER=1`` (CI: a missing book, browser or
Playwright fails instead of skipping).
"""

from __future__ import annotations

import functools
import http.server
import os
import shutil
import threading
from pathlib import Path
from urllib.parse import urlparse

import pytest

pytestmark = pytest.mark.browser

BOOK = Path(os.environ.get("REFLEXLITE_BOOK_HTML", Path(__file__).resolve().parents[1] / "book" / "_build" / "html"))
LAUNCH_ARGS = ["--no-sandbox", "--disable-gpu", "--disable-background-networking", "--disable-component-update",
               "--disable-sync", "--no-first-run"]
TIMEOUT_MS = 60_000


def _skip(reason):
    if os.environ.get("REFLEXLITE_REQUIRE_BROWSER"):
        pytest.fail(f"REFLEXLITE_REQUIRE_BROWSER is set but {reason}")
    pytest.skip(reason)


def _chromium():
    explicit = os.environ.get("REFLEXLITE_CHROMIUM")
    if explicit:
        return explicit if Path(explicit).exists() else None
    if Path("/usr/bin/chromium").exists():
        return "/usr/bin/chromium"
    return shutil.which("chromium") or shutil.which("chromium-browser")


def _pages():
    if not (BOOK / "index.html").exists():
        return ["<no built book>"]
    return sorted(p.name for p in BOOK.glob("*.html"))


@pytest.fixture(scope="module")
def server():
    if not (BOOK / "index.html").exists():
        _skip(f"no built book at {BOOK} (build it with: jupyter-book build book)")

    class Quiet(http.server.SimpleHTTPRequestHandler):
        def log_message(self, *args):
            pass

    httpd = http.server.ThreadingHTTPServer(("127.0.0.1", 0), functools.partial(Quiet, directory=str(BOOK)))
    thread = threading.Thread(target=httpd.serve_forever, daemon=True)
    thread.start()
    yield f"http://127.0.0.1:{httpd.server_address[1]}"
    httpd.shutdown()
    httpd.server_close()


@pytest.fixture(scope="module")
def browser():
    try:
        from playwright import sync_api
    except ImportError:
        _skip("Playwright for Python is not installed (pip install -e '.[browser]')")
    executable = _chromium()
    if executable is None:
        _skip("no Chromium executable (apt-get install chromium, or set REFLEXLITE_CHROMIUM)")
    with sync_api.sync_playwright() as p:
        b = p.chromium.launch(executable_path=executable, args=LAUNCH_ARGS, headless=True)
        yield b
        b.close()


class _Visit:
    """One page opened in a fresh context, with everything the console and network said."""

    def __init__(self, browser, server, name):
        self.errors, self.offsite, self.failed = [], [], []
        self.context = browser.new_context(viewport={"width": 1280, "height": 900})
        local = urlparse(server).netloc

        def route(r):
            if urlparse(r.request.url).netloc in (local, ""):  # the book itself, data: and blob: URLs
                r.continue_()
            else:
                self.offsite.append(r.request.url)
                r.abort()

        self.context.route("**/*", route)
        self.page = self.context.new_page()
        self.page.on("console", lambda m: self.errors.append(m.text) if m.type == "error" else None)
        self.page.on("pageerror", lambda e: self.errors.append(f"uncaught: {e}"))
        self.page.on("requestfailed", lambda r: self.failed.append(r.url))
        self.page.goto(f"{server}/{name}", wait_until="load", timeout=TIMEOUT_MS)
        self.page.wait_for_load_state("networkidle", timeout=TIMEOUT_MS)

    def close(self):
        self.context.close()


@pytest.fixture
def visit(browser, server):
    opened = []

    def open_(name):
        v = _Visit(browser, server, name)
        opened.append(v)
        return v

    yield open_
    for v in opened:
        v.close()


def _screenshot(target, stem, **kwargs):
    folder = os.environ.get("REFLEXLITE_SCREENSHOTS")
    if folder:
        Path(folder).mkdir(parents=True, exist_ok=True)
        target.screenshot(path=str(Path(folder) / f"{stem}.png"), **kwargs)


@pytest.mark.parametrize("name", _pages())
def test_page_loads_offline_with_images_and_a_clean_console(visit, name):
    v = visit(name)
    page = v.page
    page.evaluate("window.scrollTo(0, document.body.scrollHeight)")  # in case anything loads late
    page.wait_for_load_state("networkidle", timeout=TIMEOUT_MS)
    broken = page.evaluate(
        """() => Array.from(document.images)
               .filter(img => !(img.complete && img.naturalWidth > 0))
               .map(img => (img.currentSrc || img.src || img.id).slice(0, 120))""")
    page.evaluate("window.scrollTo(0, 0)")
    _screenshot(page, Path(name).stem, full_page=True)
    assert not v.offsite, f"{name} requested other hosts (the book must work offline): {v.offsite}"
    assert not v.failed, f"{name}: failed requests {v.failed}"
    assert not broken, f"{name}: images that did not load: {broken}"
    assert not v.errors, f"{name}: console errors {v.errors}"


def _animation_pages():
    if not (BOOK / "index.html").exists():
        return ["<no built book>"]
    return sorted(p.name for p in BOOK.glob("*.html") if 'class="animation"' in p.read_text(errors="replace"))


@pytest.mark.parametrize("name", _animation_pages())
def test_every_animation_plays(visit, name):
    from playwright import sync_api

    page = visit(name).page
    count = page.locator("div.animation").count()
    assert count > 0, f"{name} has no animation player"
    for i in range(count):
        player = page.locator("div.animation").nth(i)
        player.scroll_into_view_if_needed()
        slider = player.locator("input.anim-slider")
        image = player.locator("img")
        assert int(slider.evaluate("s => s.max")) > 0, f"animation {i} has a single frame"
        assert image.evaluate("img => img.complete && img.naturalWidth > 0"), f"animation {i}: no frame shown"
        before = (slider.evaluate("s => s.value"), image.get_attribute("src"))
        # the buttons draw their own icons: each holds an inline SVG, not an empty Font Awesome <i>
        assert player.locator("button svg").count() == player.locator("button").count() == 9
        player.locator('button[title="Play"]').click()
        try:
            page.wait_for_function(
                "([s, v]) => s.value !== v", arg=[slider.element_handle(), before[0]], timeout=10_000)
        except sync_api.TimeoutError as exc:
            pytest.fail(f"{name}, animation {i}: pressing Play did not advance the frame in 10 s ({exc!r:.80})")
        player.locator('button[title="Pause"]').click()
        assert image.get_attribute("src") != before[1], f"animation {i}: the frame did not change"
        _screenshot(player, f"{Path(name).stem}_animation{i}_playing")


def test_search_finds_myotatic(visit):
    page = visit("search.html?q=myotatic").page
    page.wait_for_selector("ul.search li", timeout=TIMEOUT_MS)
    hits = page.locator("ul.search li a").evaluate_all("links => links.map(a => a.getAttribute('href'))")
    _screenshot(page, "search_myotatic")
    assert hits, "search for 'myotatic' found nothing"
    assert any("experiment1" in h for h in hits), hits
    summary = page.locator("#search-results p, .search-summary").first.inner_text()
    assert "myotatic" in summary.lower() or "found" in summary.lower(), summary


def test_api_page_lists_the_connectivity_learner(visit):
    page = visit("api.html").page
    entry = page.locator('[id="reflexlite.learning.learner.ConnectivityLearner"]')
    assert entry.count() == 1
    assert "ConnectivityLearner" in entry.inner_text()
