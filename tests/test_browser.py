"""The built website works in a real browser, offline.

For every page of ``_toc.yml`` this loads the page in headless Chromium (Debian's
``/usr/bin/chromium`` driven by playwright) from a local ``http.server`` bound to
127.0.0.1 and checks:

* no request leaves the site (each one is blocked and reported: the book is read
  offline), no failed request, no HTTP error, no JavaScript error;
* math is typeset by MathJax (every ``.math`` element holds an ``mjx-container``,
  pages whose source has math show some) and no raw TeX delimiters are visible;
* every ``<img>`` has loaded (``naturalWidth > 0``);
* every interactive control (ipywidgets sliders, toggle buttons, dropdowns,
  checkboxes; the slider and frame buttons of matplotlib ``to_jshtml`` players)
  changes the frame shown when it is operated by keyboard or mouse, and no
  widget control is left untested;
* notebook pages offer their ``.ipynb`` for download, and the file is served.

The site comes from ``MOBILITYLAB_HTML`` (a built ``_build/html``; CI sets it to
its strict build) or, if unset, is built once into a temporary folder.
``MOBILITYLAB_BOOK`` may name another book folder (default: this repository),
which is how the explorer was tested on a throw-away notebook.
"""

from __future__ import annotations

import json
import os
import re
import socket
import subprocess
import sys
import time
import urllib.request
from pathlib import Path

import pytest
from book_toc import toc_files

CHROMIUM = Path("/usr/bin/chromium")
if not CHROMIUM.exists():
    pytest.skip(
        "browser tests need Debian's Chromium at /usr/bin/chromium "
        "(apt-get update && apt-get install -y chromium)",
        allow_module_level=True,
    )

from playwright.sync_api import Browser, Page, sync_playwright  # noqa: E402

BOOK = Path(os.environ.get("MOBILITYLAB_BOOK", Path(__file__).resolve().parents[1])).resolve()
CHROMIUM_ARGS = [
    "--headless",
    "--no-sandbox",
    "--disable-gpu",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
    "--no-first-run",
]

# JavaScript errors proved harmless; anything else fails the page.
ALLOWED_PAGE_ERRORS = [
    # sphinx-thebe (always loaded by Jupyter Book 1, Thebe itself is off) writes its
    # inline <script>const THEBE_JS_URL = ...</script> twice on pages with code cells.
    # The second copy throws on redeclaration; the first has already defined the very
    # same constants. test_page asserts that all copies are identical.
    re.compile(r"^Identifier 'THEBE_JS_URL' has already been declared$"),
]
ALLOWED_CONSOLE_ERRORS = [
    # pydata-sphinx-theme sets <html data-mode> from localStorage or "" and, on a first
    # visit (empty localStorage, as in every test), logs this and uses "auto", which is
    # its documented default. Nothing else happens.
    re.compile(r"^Got invalid theme mode: \. Resetting to auto\.$"),
]

WIDGET_VIEW = 'script[type="application/vnd.jupyter.widget-view+json"]'




def source_of(docname: str) -> Path:
    for suffix in (".ipynb", ".md"):
        if (BOOK / (docname + suffix)).exists():
            return BOOK / (docname + suffix)
    raise FileNotFoundError(f"no source for toc entry {docname!r}")


def source_has_math(source: Path) -> bool:
    """Whether the prose of a page (not its code) contains math."""
    if source.suffix == ".ipynb":
        cells = json.loads(source.read_text(encoding="utf-8"))["cells"]
        text = "\n".join(
            "".join(c["source"]) if isinstance(c["source"], list) else c["source"]
            for c in cells
            if c["cell_type"] == "markdown"
        )
    else:
        text = source.read_text(encoding="utf-8")
    text = re.sub(r"(?ms)^(```|~~~).*?^\1", "", text)  # fenced code and directives' bodies of code
    text = re.sub(r"`[^`\n]*`", "", text)  # inline code and roles
    return bool(re.search(r"\$[^$\n]+\$|\$\$|\\begin\{", text))


# --------------------------------------------------------------------------- fixtures


@pytest.fixture(scope="session")
def html_dir(tmp_path_factory) -> Path:
    given = os.environ.get("MOBILITYLAB_HTML")
    if given:
        path = Path(given)
        assert (path / "index.html").exists(), f"MOBILITYLAB_HTML={given} holds no built book"
        return path
    out = tmp_path_factory.mktemp("book")
    cmd = [sys.executable, "-c", "from jupyter_book.cli.main import main; main()",
           "build", str(BOOK), "--path-output", str(out)]
    proc = subprocess.run(cmd, capture_output=True, text=True, timeout=3600)
    assert proc.returncode == 0, f"book build failed:\n{proc.stdout[-6000:]}\n{proc.stderr[-6000:]}"
    return out / "_build" / "html"


@pytest.fixture(scope="session")
def base_url(html_dir: Path):
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    server = subprocess.Popen(
        [sys.executable, "-m", "http.server", str(port), "--bind", "127.0.0.1", "--directory", str(html_dir)],
        stdout=subprocess.DEVNULL,
        stderr=subprocess.DEVNULL,
    )
    url = f"http://127.0.0.1:{port}/"
    try:
        deadline = time.monotonic() + 20
        while True:
            try:
                with urllib.request.urlopen(url + "index.html", timeout=2) as r:
                    assert r.status == 200
                break
            except OSError:
                if time.monotonic() > deadline or server.poll() is not None:
                    raise RuntimeError("http.server did not start")
                time.sleep(0.2)
        yield url
    finally:
        server.terminate()
        server.wait(timeout=10)


@pytest.fixture(scope="session")
def browser():
    with sync_playwright() as p:
        b = p.chromium.launch(executable_path=str(CHROMIUM), args=CHROMIUM_ARGS, headless=True)
        try:
            yield b
        finally:
            b.close()


# --------------------------------------------------------------------------- helpers

_VISIBLE_JS = """() => {
window.__mlabVisible = e => {
  const r = e.getBoundingClientRect();
  const s = getComputedStyle(e);
  return r.width > 0 && r.height > 0 && s.visibility !== 'hidden' && s.display !== 'none';
};
window.__mlabSignature = (container, control) => {
  const imgs = Array.from(container.querySelectorAll('img'))
    .filter(window.__mlabVisible).map(i => i.currentSrc || i.src);
  const clone = container.cloneNode(true);
  // text outside the operated control (its own readout does not count)
  const path = [];
  for (let e = control; e && e !== container; e = e.parentElement) {
    path.unshift(Array.prototype.indexOf.call(e.parentElement.children, e));
  }
  let c = clone;
  for (const i of path) c = c.children[i];
  if (c && c !== clone) c.remove();
  return JSON.stringify({imgs: imgs, text: clone.textContent.replace(/\\s+/g, ' ').trim()});
};
return true;
}"""


def _signature(page: Page, container_sel: str, control_sel: str) -> dict:
    return json.loads(
        page.evaluate(
            "([a, b]) => window.__mlabSignature(document.querySelector(a), document.querySelector(b))",
            [container_sel, control_sel],
        )
    )


def _short(sig: dict) -> str:
    """Readable form of a signature (image sources can be long data URLs)."""
    imgs = [src if len(src) < 60 else f"{src[:30]}...({len(src)} chars, {hash(src) & 0xFFFF:04x})" for src in sig["imgs"]]
    return f"images {imgs}, text {sig['text'][:80]!r}"


def _changed(before: dict, after: dict) -> bool:
    if before["imgs"] or after["imgs"]:
        return before["imgs"] != after["imgs"]
    return before["text"] != after["text"]


def _wait_changed(page: Page, container: str, control: str, before: dict, timeout: float = 5.0) -> dict:
    deadline = time.monotonic() + timeout
    while True:
        after = _signature(page, container, control)
        if _changed(before, after) or time.monotonic() > deadline:
            return after
        page.wait_for_timeout(100)


def _tag_controls(page: Page) -> list[dict]:
    """Mark every control with data-mlab-id; return kind, ids of control and container."""
    return page.evaluate(
        """() => {
      const out = [];
      let k = 0;
      const mark = (el, kind, container) => {
        el.dataset.mlabId = 'c' + k;
        if (!container.dataset.mlabId) container.dataset.mlabId = 'v' + k;
        out.push({kind: kind, control: '[data-mlab-id="c' + k + '"]',
                  container: '[data-mlab-id="' + container.dataset.mlabId + '"]'});
        k += 1;
      };
      const view = el => el.closest('.widget-subarea') || el.closest('.cell_output') || el.parentElement;
      const covered = new Set();
      const cover = el => el.querySelectorAll('input, select, button, textarea, [tabindex]')
                            .forEach(x => covered.add(x));
      document.querySelectorAll('.widget-slider').forEach(el => { mark(el, 'slider', view(el)); cover(el); });
      document.querySelectorAll('.widget-toggle-buttons').forEach(el => { mark(el, 'toggle', view(el)); cover(el); });
      document.querySelectorAll('.widget-dropdown').forEach(el => { mark(el, 'dropdown', view(el)); cover(el); });
      document.querySelectorAll('.widget-checkbox').forEach(el => { mark(el, 'checkbox', view(el)); cover(el); });
      document.querySelectorAll('.widget-readout').forEach(el => covered.add(el));
      document.querySelectorAll('div.animation').forEach(el => { mark(el, 'animation', el); cover(el); });
      document.querySelectorAll('.jupyter-widgets input, .jupyter-widgets select, .jupyter-widgets button,'
                                + ' .jupyter-widgets textarea').forEach(el => {
        if (!covered.has(el)) out.push({kind: 'untested', control: el.outerHTML.slice(0, 200)});
      });
      return out;
    }"""
    )


def _operate_widget(page: Page, c: dict) -> list[str]:
    """Operate one widget control like a reader; return problems."""
    control, container = c["control"], c["container"]
    before = _signature(page, container, control)
    if c["kind"] == "slider":
        handle = page.locator(control + " .noUi-handle").first
        now = handle.get_attribute("aria-valuenow")
        handle.focus()
        page.keyboard.press("ArrowRight")
        if handle.get_attribute("aria-valuenow") == now:  # at its maximum
            page.keyboard.press("ArrowLeft")
        if handle.get_attribute("aria-valuenow") == now:
            return [f"slider {control} did not move with the arrow keys"]
    elif c["kind"] == "toggle":
        buttons = page.locator(control + " button:not(.mod-active)")
        if buttons.count() == 0:
            return [f"toggle buttons {control} have nothing to switch to"]
        buttons.first.click()
    elif c["kind"] == "dropdown":
        select = page.locator(control + " select")
        options = select.locator("option")
        current = select.evaluate("s => s.selectedIndex")
        if options.count() < 2:
            return [f"dropdown {control} has fewer than two options"]
        select.select_option(index=1 if current == 0 else 0)
    elif c["kind"] == "checkbox":
        page.locator(control + " input").first.click()
    after = _wait_changed(page, container, control, before)
    if not _changed(before, after):
        return [f"{c['kind']} {control} did not change what is shown (before: {_short(before)}; after: {_short(after)})"]
    return []


def _operate_animation(page: Page, c: dict) -> list[str]:
    """Slider and frame buttons of a matplotlib jshtml player change the frame."""
    problems = []
    root = c["control"]
    slider = page.locator(root + " input.anim-slider")
    if slider.count() != 1:
        return [f"animation {root} has no frame slider"]
    frames = int(slider.get_attribute("max") or 0) + 1
    if frames < 2:
        return [f"animation {root} has fewer than two frames"]
    # Icons are drawn by the theme's Font Awesome (animation_html dropped the CDN link).
    no_icon = page.evaluate(
        "r => Array.from(document.querySelectorAll(r + ' button')).filter(b => !b.querySelector('svg')).length",
        root,
    )
    if no_icon:
        problems.append(f"animation {root}: {no_icon} buttons without an icon (use mobilitylab.notebook.animation.animation_html)")

    def to_middle():
        slider.evaluate("s => { s.value = Math.floor(s.max / 2); s.dispatchEvent(new Event('input')); }")
        page.wait_for_timeout(50)

    def check(action_name, act, settle=None):
        to_middle()
        before = _signature(page, root, root + " .anim-buttons")
        act()
        after = _wait_changed(page, root, root + " .anim-buttons", before)
        if settle:
            settle()
        if not _changed(before, after):
            problems.append(f"animation {root}: {action_name} did not change the frame")

    def key_right():
        slider.focus()
        page.keyboard.press("ArrowRight")

    check("frame slider (ArrowRight)", key_right)
    pause = page.locator(root + ' button[onclick$=".pause_animation()"]')
    for name in ("first_frame", "previous_frame", "next_frame", "last_frame", "play_animation", "reverse_animation"):
        button = page.locator(root + f' button[onclick$=".{name}()"]')
        if button.count() != 1:
            problems.append(f"animation {root}: no {name} button")
            continue
        check(name, button.click, settle=pause.click if name.endswith("animation") else None)
    # Pause must stop the motion.
    page.locator(root + ' button[onclick$=".play_animation()"]').click()
    pause.click()
    page.wait_for_timeout(200)
    held = _signature(page, root, root + " .anim-buttons")
    page.wait_for_timeout(600)
    if _changed(held, _signature(page, root, root + " .anim-buttons")):
        problems.append(f"animation {root}: pause did not stop it")
    return problems


# --------------------------------------------------------------------------- tests

PAGES = toc_files(BOOK)


@pytest.mark.parametrize("docname", PAGES)
def test_page(docname: str, browser: Browser, base_url: str, html_dir: Path):
    source = source_of(docname)
    assert (html_dir / (docname + ".html")).exists(), f"{docname}.html was not built"
    problems: list[str] = []
    context = browser.new_context(viewport={"width": 1280, "height": 900})

    def route(r):
        if r.request.url.startswith(base_url):
            r.continue_()
        else:
            problems.append(f"request outside the site (blocked; the book must work offline): {r.request.url}")
            r.abort()

    context.route("**/*", route)
    page = context.new_page()
    page.on("requestfailed", lambda r: problems.append(f"failed request {r.url}: {r.failure}"))
    page.on("response", lambda r: r.status >= 400 and problems.append(f"HTTP {r.status} for {r.url}"))
    page.on(
        "pageerror",
        lambda e: None if any(p.search(str(e.message)) for p in ALLOWED_PAGE_ERRORS)
        else problems.append(f"JavaScript error: {e.message}"),
    )
    page.on(
        "console",
        lambda m: None if m.type != "error" or any(p.search(m.text) for p in ALLOWED_CONSOLE_ERRORS)
        else problems.append(f"console error: {m.text} at {m.location.get('url')}"),
    )
    try:
        response = page.goto(base_url + docname + ".html", wait_until="load", timeout=60_000)
        assert response is not None and response.status == 200
        page.wait_for_load_state("networkidle", timeout=60_000)
        page.evaluate(_VISIBLE_JS)

        # The allowed THEBE_JS_URL error is harmless only if every copy is identical.
        thebe = page.evaluate(
            "() => Array.from(document.scripts).filter(s => s.text.includes('const THEBE_JS_URL'))"
            ".map(s => s.text.trim())"
        )
        assert len(set(thebe)) <= 1, f"differing THEBE_JS_URL scripts: {thebe}"

        assert page.locator("article h1, main h1").count() >= 1, "page has no title"

        # --- widgets rendered (the embedded state is turned into views after load)
        views = page.locator(WIDGET_VIEW).count()
        if views:
            page.wait_for_function(
                """sel => Array.from(document.querySelectorAll(sel)).every(s => {
                     const p = s.previousElementSibling;
                     return p && p.classList.contains('widget-subarea') && p.childElementCount > 0; })""",
                arg=WIDGET_VIEW,
                timeout=60_000,
            )

        # --- math
        has_mathjax = page.evaluate("() => !!(window.MathJax && window.MathJax.startup)")
        if has_mathjax:
            page.evaluate("() => MathJax.startup.promise.then(() => true)")
        math = page.evaluate(
            "() => [document.querySelectorAll('.math').length,"
            " Array.from(document.querySelectorAll('.math')).filter(e => !e.querySelector('mjx-container')).length,"
            " document.querySelectorAll('mjx-container').length]"
        )
        n_math, n_untypeset, n_mjx = math
        if n_math and not has_mathjax:
            problems.append("page has math but MathJax did not load")
        if n_untypeset:
            problems.append(f"{n_untypeset} of {n_math} math elements were not typeset")
        if source_has_math(source) and n_mjx == 0:
            problems.append("the source has math but no MathJax output is on the page")
        raw = page.evaluate(
            r"""() => {
              const main = (document.querySelector('article') || document.body).cloneNode(true);
              main.querySelectorAll('pre, code, script, style, textarea, mjx-container, .highlight')
                  .forEach(e => e.remove());
              const t = main.textContent;
              return ['\\(', '\\)', '\\[', '\\]', '$$', '\\begin{'].filter(d => t.includes(d));
            }"""
        )
        if raw:
            problems.append(f"raw TeX visible in the text: {raw}")

        # --- images
        broken = page.evaluate(
            """async () => {
              const imgs = Array.from(document.images);
              imgs.forEach(i => { i.loading = 'eager'; });
              await Promise.all(imgs.map(i => i.complete ? null : new Promise(r => {
                i.addEventListener('load', r, {once: true});
                i.addEventListener('error', r, {once: true});
                setTimeout(r, 15000); })));
              return imgs.filter(i => !(i.naturalWidth > 0)).map(i => (i.currentSrc || i.src).slice(0, 120));
            }"""
        )
        if broken:
            problems.append(f"images not loaded: {broken}")

        # --- controls
        controls = _tag_controls(page)
        print(f"{docname}: operated", [c["kind"] for c in controls])
        for c in controls:
            if c["kind"] == "untested":
                problems.append(f"widget control of a kind this test does not operate: {c['control']}")
            elif c["kind"] == "animation":
                problems.extend(_operate_animation(page, c))
            else:
                problems.extend(_operate_widget(page, c))

        # --- download of the notebook
        if source.suffix == ".ipynb":
            link = page.locator(f'a[href$="_sources/{docname}.ipynb"]')
            if link.count() == 0:
                problems.append("no .ipynb download button")
            else:
                got = page.request.get(link.first.evaluate("a => a.href"))
                if got.status != 200 or "cells" not in got.json():
                    problems.append(f"the .ipynb download is not served (HTTP {got.status})")
    finally:
        context.close()
    assert not problems, f"{docname}:\n  " + "\n  ".join(problems)
