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

import hashlib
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
    # strictly, as CI builds it: every warning is an error
    cmd = [sys.executable, "-c", "from jupyter_book.cli.main import main; main()",
           "build", str(BOOK), "--path-output", str(out), "-W", "-n", "--keep-going"]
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
    sig = json.loads(
        page.evaluate(
            "([a, b]) => window.__mlabSignature(document.querySelector(a), document.querySelector(b))",
            [container_sel, control_sel],
        )
    )
    # the rendered pixels of every visible image (a widget image gets a new blob: src for the same picture)
    imgs = page.locator(container_sel + " img")
    sig["pixels"] = [hashlib.sha1(imgs.nth(k).screenshot(animations="disabled")).hexdigest()
                     for k in range(imgs.count()) if imgs.nth(k).is_visible()]
    return sig


def _short(sig: dict) -> str:
    """Readable form of a signature (image sources can be long data URLs)."""
    imgs = [src if len(src) < 60 else f"{src[:30]}...({len(src)} chars, {hash(src) & 0xFFFF:04x})"
            for src in sig["imgs"]]
    return f"images {imgs}, text {sig['text'][:80]!r}"


def _changed(before: dict, after: dict) -> bool:
    if before["imgs"] or after["imgs"]:
        return before["pixels"] != after["pixels"]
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
        return [f"{c['kind']} {control} did not change what is shown "
                f"(before: {_short(before)}; after: {_short(after)})"]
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
        problems.append(f"animation {root}: {no_icon} buttons without an icon "
                        f"(use mobilitylab.notebook.animation.animation_html)")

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


# --------------------------------------------------------------------------- 3-D views (issue 12)
#
# The three chapters with a 3-D view (mobilitylab.notebook.viewer3d): on the built site, with every
# request outside it blocked, a mouse drag turns the view and each slider re-poses the bodies; both
# are judged by the PIXELS of the WebGL canvas (locator.screenshot()), and the camera must stay
# where the drag left it when a slider moves.  The same view also runs the way Jupyter shows it
# (the outputs of a kernel, with the library inlined by viewer3d.load_library() and no _static/).

VIEW3D_PAGES = {
    # docname: (phi1 range the slider must cover in degrees, tolerance, wraps around a full turn)
    "book/bricard_trihedral": ((-210.0, 30.0), 1e-6, False),
    "book/bricard_line_symmetric": ((-21.47, 201.47), 0.01, False),
    "book/homokinetic": ((0.0, 360.0), 1e-6, True),
}
PAGE_WEIGHT_LIMIT = 3_000_000
"""Bytes: a chapter page with its own images and data (the shared _static/ files excluded)."""

_VIEW_STATE_JS = """root => {
  const v = root.__mlab3d;
  const readout = Array.from(root.querySelectorAll('.mlab3d-readout span')).map(s => s.textContent);
  const markers = Array.from(root.querySelectorAll('.mlab3d-plot circle'))
    .map(c => c.getAttribute('cx') + ',' + c.getAttribute('cy'));
  return {camera: v.camera.position.toArray().concat(v.camera.quaternion.toArray()),
          frame: root.dataset.frame, readout: readout, markers: markers};
}"""


def _offline_context(browser: Browser, base_url: str | None, problems: list[str]):
    context = browser.new_context(viewport={"width": 1280, "height": 1000})

    def route(r):
        if base_url and r.request.url.startswith(base_url):
            r.continue_()
        else:
            problems.append(f"request outside the site (blocked): {r.request.url}")
            r.abort()

    context.route("**/*", route)
    return context


def _watch(page: Page, problems: list[str]) -> None:
    page.on("requestfailed", lambda r: problems.append(f"failed request {r.url}: {r.failure}"))
    page.on("response", lambda r: r.status >= 400 and problems.append(f"HTTP {r.status} for {r.url}"))
    page.on("pageerror", lambda e: None if any(p.search(str(e.message)) for p in ALLOWED_PAGE_ERRORS)
            else problems.append(f"JavaScript error: {e.message}"))
    page.on("console", lambda m: None if m.type != "error" or any(p.search(m.text) for p in ALLOWED_CONSOLE_ERRORS)
            else problems.append(f"console error: {m.text}"))


def _canvas_pixels(page: Page, root: str) -> bytes:
    page.wait_for_timeout(150)  # let the render after the last event reach the screen
    return page.locator(root + " canvas.mlab3d-canvas").screenshot()


def _exercise_view(page: Page, root: str, phi1_range=None, tol=0.0, wraps=False) -> list[str]:
    """Drag, zoom and every control of one 3-D view; return problems."""
    problems: list[str] = []
    page.wait_for_selector(root + "[data-ready]", timeout=90_000)
    ready = page.get_attribute(root, "data-ready")
    if ready != "true":
        return [f"{root}: the 3-D view did not start: {page.text_content(root + ' .mlab3d-status')!r}"]
    data = json.loads(page.text_content(root + " script.mlab3d-data"))
    canvas = page.locator(root + " canvas.mlab3d-canvas")
    box = canvas.bounding_box()
    if box is None or box["width"] < 400 or box["height"] < 300:
        problems.append(f"{root}: canvas too small or hidden: {box}")
        return problems
    canvas.scroll_into_view_if_needed()
    box = canvas.bounding_box()

    # --- the labels: body numbers and joint names are on the picture, readable
    labels = page.evaluate(
        """r => Array.from(document.querySelectorAll(r + ' .mlab3d-label')).filter(e => e.style.display !== 'none')
                .map(e => [e.className, e.textContent, parseFloat(getComputedStyle(e).fontSize)])""", root)
    bodies = {t for c, t, _ in labels if "mlab3d-body" in c}
    joints = [t for c, t, _ in labels if "mlab3d-joint" in c]
    if len(bodies) < 4 or len(joints) < 2:
        problems.append(f"{root}: body numbers {sorted(bodies)} and joint labels {joints} on the view are too few")
    small = [t for _, t, px in labels if px < 14]
    if small:
        problems.append(f"{root}: labels below 14 px: {small}")
    readout_px = page.evaluate(
        "r => Array.from(document.querySelectorAll(r + ' .mlab3d-readout span, ' + r + ' .mlab3d-control'))"
        ".map(e => parseFloat(getComputedStyle(e).fontSize))", root)
    if not readout_px or min(readout_px) < 14:
        problems.append(f"{root}: readout or control text below 14 px: {readout_px}")

    # --- the phi1 slider covers the whole range in steps of 2 deg or less
    phi1 = next((c for c in data["controls"] if c["key"] == "phi1"), None)
    if phi1 is None:
        problems.append(f"{root}: no phi1 control")
    elif phi1_range is not None:
        values = phi1["values"]
        steps = [b - a for a, b in zip(values, values[1:])]
        lo, hi = phi1_range
        end = values[-1] + (steps[-1] if wraps else 0.0)
        if max(steps) > 2.0 + 1e-9 or min(steps) <= 0:
            problems.append(f"{root}: phi1 steps from {min(steps)} to {max(steps)} deg (must be 0 < step <= 2)")
        if abs(values[0] - lo) > tol or abs(end - hi) > tol:
            problems.append(f"{root}: phi1 runs from {values[0]} to {end} deg, not over [{lo}, {hi}]")

    # --- a mouse drag turns the view
    before = _canvas_pixels(page, root)
    state0 = page.eval_on_selector(root, _VIEW_STATE_JS)
    cx, cy = box["x"] + box["width"] / 2, box["y"] + box["height"] / 2
    page.mouse.move(cx, cy)
    page.mouse.down()
    page.mouse.move(cx + 160, cy + 50, steps=10)
    page.mouse.up()
    turned = _canvas_pixels(page, root)
    state1 = page.eval_on_selector(root, _VIEW_STATE_JS)
    if turned == before:
        problems.append(f"{root}: a mouse drag did not change the picture")
    if state1["camera"] == state0["camera"]:
        problems.append(f"{root}: a mouse drag did not move the camera")
    if state1["frame"] != state0["frame"]:
        problems.append(f"{root}: a mouse drag changed the pose")
    # --- the wheel zooms
    page.mouse.move(cx, cy)
    page.mouse.wheel(0, -400)
    zoomed = _canvas_pixels(page, root)
    if zoomed == turned:
        problems.append(f"{root}: the mouse wheel did not zoom")
    state1 = page.eval_on_selector(root, _VIEW_STATE_JS)

    # --- every control re-poses the bodies, the camera stays, the readout and the plot follow
    last = zoomed
    for c in data["controls"]:
        sel = f'{root} [data-key="{c["key"]}"]'
        control = page.locator(sel)
        text0 = control.get_attribute("aria-valuetext") or ""
        if c["kind"] == "select":
            current = control.evaluate("s => s.selectedIndex")
            control.select_option(index=0 if current else 1)
        else:
            control.focus()
            page.keyboard.press("ArrowRight")
            if control.get_attribute("aria-valuetext") == text0:  # at its maximum
                page.keyboard.press("ArrowLeft")
        text1 = control.get_attribute("aria-valuetext") or ""
        after = _canvas_pixels(page, root)
        state2 = page.eval_on_selector(root, _VIEW_STATE_JS)
        name = f"{root}: control {c['key']!r}"
        if text1 == text0 or not text1.startswith(c["label"]):
            problems.append(f"{name}: aria-valuetext {text0!r} -> {text1!r} does not announce the new value")
        if c["kind"] == "range" and c["unit"] and not text1.endswith(c["unit"]):
            problems.append(f"{name}: aria-valuetext {text1!r} lacks the unit {c['unit']!r}")
        if after == last:
            problems.append(f"{name}: moving it did not change the picture")
        if state2["frame"] == state1["frame"]:
            problems.append(f"{name}: moving it did not change the pose")
        if state2["camera"] != state1["camera"]:
            problems.append(f"{name}: moving it moved the camera ({state1['camera']} -> {state2['camera']})")
        if state2["readout"] == state1["readout"] and c["key"] == "phi1":
            problems.append(f"{name}: the readout did not follow ({state2['readout']})")
        if data.get("plot") and state2["markers"] == state1["markers"]:
            problems.append(f"{name}: the plot's markers did not follow")
        last, state1 = after, state2
    return problems


@pytest.mark.parametrize("docname", [d for d in VIEW3D_PAGES if d in PAGES])
def test_view3d(docname: str, browser: Browser, base_url: str, html_dir: Path):
    """On the built site, offline: the 3-D view turns with the mouse and its sliders pose it (canvas pixels)."""
    html = (html_dir / (docname + ".html")).read_text(encoding="utf-8")
    assert 'class="mlab3d"' in html, f"{docname} has no 3-D view"
    problems: list[str] = []
    context = _offline_context(browser, base_url, problems)
    page = context.new_page()
    _watch(page, problems)
    try:
        page.goto(base_url + docname + ".html", wait_until="load", timeout=60_000)
        roots = page.evaluate("() => Array.from(document.querySelectorAll('.mlab3d')).map(e => '#' + e.id)")
        assert roots, "no .mlab3d element on the page"
        phi1_range, tol, wraps = VIEW3D_PAGES[docname]
        for root in roots:
            problems.extend(_exercise_view(page, root, phi1_range, tol, wraps))
        if docname == "book/homokinetic":
            page.reload(wait_until="load")
            page.wait_for_selector(roots[0] + "[data-ready]", timeout=90_000)
            readout = page.eval_on_selector(roots[0], _VIEW_STATE_JS)["readout"]
            angles = [float(t.split("=")[-1].strip(" °").replace("\u2212", "-")) for t in readout if t.startswith("φ2")]
            beta = page.get_attribute(roots[0] + ' [data-key="beta"]', "aria-valuetext")
            if len(angles) != 2 or abs(angles[0] - angles[1]) < 2.0:
                problems.append(f"the homokinetic view opens where both couplings agree ({beta}: {readout})")
    finally:
        context.close()
    assert not problems, f"{docname}:\n  " + "\n  ".join(problems)


def test_view3d_in_jupyter(browser: Browser, tmp_path: Path):
    """A kernel's outputs, shown as JupyterLab shows them (innerHTML, scripts re-created), work without _static/."""
    import nbformat
    from nbclient import NotebookClient

    nb = nbformat.v4.new_notebook()
    nb.cells = [nbformat.v4.new_code_cell("from mobilitylab.notebook import viewer3d\n"
                                          "from mobilitylab.viz import threejs\nviewer3d.load_library()"),
                nbformat.v4.new_code_cell("viewer3d.show(threejs.trihedral_view(step_deg=10.0))")]
    NotebookClient(nb, timeout=300, kernel_name="python3", resources={"metadata": {"path": str(tmp_path)}}).execute()
    outputs = [o["data"]["text/html"] for c in nb.cells for o in c.outputs if "text/html" in o.get("data", {})]
    assert len(outputs) == 2, "load_library() and show() each give one HTML output"
    problems: list[str] = []
    context = _offline_context(browser, None, problems)
    page = context.new_page()
    _watch(page, problems)
    try:
        page.set_content("<html><head><meta charset='utf-8'></head><body style='width: 900px'>"
                         "<div id='out0'></div><div id='out1'></div></body></html>")
        # JupyterLab's notebook takes the arrow keys on the document and cancels them (seen in JupyterLab 4.6)
        page.evaluate("() => document.addEventListener('keydown', e => { if (e.key.startsWith('Arrow')) "
                      "e.preventDefault(); })")
        for k, html in enumerate(outputs):  # as @jupyterlab/rendermime renders trusted HTML
            page.evaluate(
                """([id, html]) => { const host = document.getElementById(id); host.innerHTML = html;
                     host.querySelectorAll('script').forEach(old => { const s = document.createElement('script');
                       for (const a of old.attributes) s.setAttribute(a.name, a.value);
                       s.textContent = old.textContent; old.replaceWith(s); }); }""",
                [f"out{k}", html])
        root = page.evaluate("() => '#' + document.querySelector('.mlab3d').id")
        problems.extend(_exercise_view(page, root))
    finally:
        context.close()
    assert not problems, "in Jupyter:\n  " + "\n  ".join(problems)


def _site_weight():
    import importlib.util

    spec = importlib.util.spec_from_file_location("site_weight",
                                                  Path(__file__).resolve().parents[1] / "tools" / "site_weight.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


@pytest.mark.parametrize("docname", PAGES)
def test_page_weight(docname: str, html_dir: Path):
    """No page with its own images and data is over 3 MB (the shared _static/ files are not counted)."""
    w = _site_weight().page_weight(html_dir, docname)
    assert w["total"] <= PAGE_WEIGHT_LIMIT, (
        f"{docname} weighs {w['total'] / 1e6:.2f} MB (HTML {w['html'] / 1e6:.2f} MB + {w['files']} own files "
        f"{w['own_files'] / 1e6:.2f} MB), over {PAGE_WEIGHT_LIMIT / 1e6:.0f} MB")


# --------------------------------------------------------------------------- book figures, code share, corrections

BOOK_FIGURES = [f"4.{k}" for k in range(1, 13)]
#: Largest share of a chapter page's visible text that may be code (visible input cells).
MAX_CODE_SHARE = 0.2
#: Pages whose visible code share is checked: every chapter (notebook) of the toc.
CHAPTERS = [d for d in PAGES if source_of(d).suffix == ".ipynb"]


def _offline_page(browser: Browser, base_url: str, problems: list[str]):
    """A page in a fresh offline context (see :func:`_offline_context`)."""
    context = _offline_context(browser, base_url, problems)
    return context, context.new_page()


def _figure_pages(html_dir: Path) -> dict[str, list[str]]:
    """Book figure number -> the chapter pages whose HTML has a caption naming it."""
    found: dict[str, list[str]] = {n: [] for n in BOOK_FIGURES}
    for doc in CHAPTERS:
        html = (html_dir / (doc + ".html")).read_text(encoding="utf-8")
        for n in BOOK_FIGURES:
            if re.search(rf"cf\. Fig\. {re.escape(n)}(?!\d)", html):
                found[n].append(doc)
    return found


@pytest.mark.parametrize("number", BOOK_FIGURES)
def test_book_figure(number: str, browser: Browser, base_url: str, html_dir: Path):
    """Fig. ``number`` of the book has a numbered figure whose caption names it, cited in the prose,
    with its image loaded and shown at a size where its smallest label is at least 11 px."""
    from mobilitylab.viz.book_figures import MIN_FONT_PT

    pages = _figure_pages(html_dir)[number]
    assert pages, f"no chapter has a figure whose caption says 'cf. Fig. {number} of the book'"
    problems: list[str] = []
    context, page = _offline_page(browser, base_url, problems)
    try:
        for doc in pages:
            page.goto(base_url + doc + ".html", wait_until="load", timeout=60_000)
            info = page.evaluate(
                r"""async (n) => {
                  const re = new RegExp('cf\\. Fig\\. ' + n.replace('.', '\\.') + '(?!\\d)');
                  const figs = Array.from(document.querySelectorAll('article figure'))
                    .filter(f => f.querySelector('figcaption') && re.test(f.querySelector('figcaption').textContent));
                  const out = [];
                  for (const f of figs) {
                    const img = f.querySelector('img');
                    if (img) { img.loading = 'eager'; img.scrollIntoView();
                      if (!img.complete) await new Promise(r => { img.onload = r; img.onerror = r;
                                                               setTimeout(r, 10000); }); }
                    const num = f.querySelector('figcaption .caption-number');
                    out.push({id: f.id, number: num ? num.textContent.trim() : null,
                              natural: img ? img.naturalWidth : 0, shown: img ? img.clientWidth : 0,
                              svg: img ? /\.svg$/.test(img.src) : false,
                              cited: f.id ? document.querySelectorAll(
                                'article a[href="#' + f.id + '"] .std-numref').length : 0});
                  }
                  return out;
                }""",
                number,
            )
            if not info:
                problems.append(f"{doc}: the caption naming Fig. {number} is not in a <figure>")
            for f in info:
                where = f"{doc}#{f['id']}"
                if not (f["number"] and re.match(r"^Fig\. [\d.]+$", f["number"])):
                    problems.append(f"{where}: the figure is not numbered ({f['number']!r})")
                if not f["cited"]:
                    problems.append(f"{where}: no {{numref}} reference to the figure in the prose")
                if not f["natural"]:
                    problems.append(f"{where}: image not loaded")
                    continue
                if not f["svg"]:
                    problems.append(f"{where}: not an SVG image")
                smallest_px = MIN_FONT_PT * 4 / 3 * f["shown"] / f["natural"]
                if smallest_px < 11:
                    problems.append(f"{where}: shown at {f['shown']} of {f['natural']} px, so its "
                                    f"smallest label is {smallest_px:.1f} px (< 11)")
    finally:
        context.close()
    assert not problems, "\n".join(problems)


@pytest.mark.parametrize("docname", CHAPTERS)
def test_visible_code_share(docname: str, browser: Browser, base_url: str):
    """Prose and pictures lead: visible code is at most a fifth of the visible text, and no
    visible line of code is wider than the column (no horizontal scrollbar)."""
    problems: list[str] = []
    context, page = _offline_page(browser, base_url, problems)
    try:
        page.goto(base_url + docname + ".html", wait_until="load", timeout=60_000)
        page.wait_for_load_state("networkidle", timeout=60_000)
        m = page.evaluate(
            r"""() => {
              const art = document.querySelector('article');
              const shown = e => e.checkVisibility({visibilityProperty: true, contentVisibilityAuto: false});
              const len = t => t.replace(/\s+/g, '').length;
              const inputs = Array.from(art.querySelectorAll('.cell_input')).filter(shown);
              const wide = inputs.map(e => e.querySelector('pre')).filter(p => p && p.scrollWidth > p.clientWidth + 2)
                .map(p => p.innerText.split('\n').reduce((a, b) => b.length > a.length ? b : a, ''));
              return {code: inputs.reduce((s, e) => s + len(e.innerText), 0), text: len(art.innerText),
                      cells: inputs.length, wide: wide};
            }"""
        )
    finally:
        context.close()
    share = m["code"] / max(m["text"], 1)
    print(f"{docname}: {m['cells']} open code cells, code {m['code']} of {m['text']} visible chars ({share:.1%})")
    assert not problems, "\n".join(problems)
    assert share <= MAX_CODE_SHARE, (f"{docname}: visible code is {share:.1%} of the visible text "
                                     f"(> {MAX_CODE_SHARE:.0%}); fold checks and plumbing")
    assert not m["wide"], f"{docname}: code lines wider than the column: {m['wide']}"


def test_corrections_page(browser: Browser, base_url: str, html_dir: Path):
    """The page listing the book's corrections of its source exists, and every entry links to the
    place in a chapter that shows the evidence (the target page loads and holds the anchor)."""
    doc = "book/corrections"
    assert doc in PAGES, "book/corrections is not in _toc.yml"
    problems: list[str] = []
    context, page = _offline_page(browser, base_url, problems)
    try:
        page.goto(base_url + doc + ".html", wait_until="load", timeout=60_000)
        entries = page.evaluate(
            r"""() => Array.from(document.querySelectorAll('article .admonition.correction-entry'))
              .map(s => ({id: s.id, title: (s.querySelector('.admonition-title') || s).textContent.trim().slice(0, 80),
                          links: Array.from(s.querySelectorAll('a.reference.internal'))
                            .map(a => a.href).filter(h => h.includes('#') && !h.includes('corrections.html'))}))"""
        )
        assert len(entries) >= 8, f"expected at least 8 corrections, found {len(entries)}: {entries}"
        if page.locator("article .admonition.correction-entry:not(.correction)").count():
            problems.append("every entry uses the one correction style (class 'correction')")
        for e in entries:
            if not e["links"]:
                problems.append(f"{e['title']}: no link to the chapter that shows it")
            for href in e["links"]:
                url, anchor = href.split("#", 1)
                r = page.goto(url, wait_until="load", timeout=60_000)
                if r is None or r.status != 200:
                    problems.append(f"{e['title']}: {url} does not load")
                elif not page.evaluate("id => !!document.getElementById(id)", anchor):
                    problems.append(f"{e['title']}: {href} has no target #{anchor}")
    finally:
        context.close()
    assert not problems, "\n".join(problems)
