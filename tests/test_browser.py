"""The built website works in a real browser, offline.

For every page of ``_toc.yml`` this loads the page in headless Chromium (Debian's
``/usr/bin/chromium`` driven by playwright) from a local ``http.server`` bound to
127.0.0.1 and checks:

* no request leaves the site (each one is blocked and reported: the book is read
  offline), no failed request, no HTTP error, no JavaScript error;
* math is typeset by MathJax (every ``.math`` element holds an ``mjx-container``,
  pages whose source has math show some) and no raw TeX delimiters are visible;
* every ``<img>`` has loaded (``naturalWidth > 0``);
* the page has exactly the controls ``PAGE_CONTROLS`` lists for it (3-D views,
  animation players, trimesh viewers, ipywidgets): a listed control that is
  missing fails, and so does a control that is not listed;
* every control is operated by keyboard or mouse like a reader would, and is
  judged by the rendered PIXELS (element screenshots) before and after: ipywidgets
  sliders, toggle buttons, dropdowns, checkboxes; every part of a matplotlib
  ``to_jshtml`` player (frame slider, frame buttons, pause, speed, repetition
  modes); trimesh's viewer and the 3-D views (drag, wheel, their sliders); a
  control found but not operated fails;
* all of this in every frame of the page: iframes (trimesh's viewer is one) are
  checked like the page itself (``page.frames``), and ``test_checks_reach_into_iframes``
  proves it on a synthetic page with a broken image, a JavaScript error and a dead
  player inside an iframe;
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
    _NO_CHROMIUM = ("browser tests need Debian's Chromium at /usr/bin/chromium "
                    "(apt-get update && apt-get install -y chromium)")
    if os.environ.get("MOBILITYLAB_HTML"):  # a built site was handed over to be tested (CI): not testing it fails
        raise RuntimeError(_NO_CHROMIUM + "; MOBILITYLAB_HTML is set, so the site must be tested")
    pytest.skip(_NO_CHROMIUM, allow_module_level=True)

from playwright.sync_api import Browser, Frame, Page, sync_playwright  # noqa: E402
from playwright.sync_api import TimeoutError as PlaywrightTimeoutError  # noqa: E402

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


# --------------------------------------------------------------------------- the controls of each page
#
# One list, checked both ways by test_controls_listed: every control named here must be on its page,
# and a page may have no control that is not named here (pages not listed have none).  Names:
#   view3d:canvas         the canvas of a 3-D view (mobilitylab.notebook.viewer3d): drag turns, wheel zooms
#   view3d:<key>          a slider or select of that view, by its data-key (phi1, beta, branch)
#   trimesh:canvas        the canvas of trimesh's notebook viewer (an iframe of its own): drag turns, wheel zooms
#   animation:<part>      a part of a matplotlib to_jshtml player (mobilitylab.notebook.animation)
#   widget:<kind>:<label> an ipywidgets control (slider, toggle, dropdown, checkbox) by its label
# A second view or player on the same page is view3d#2, animation#2; a control inside an iframe has the
# prefix iframe#<k>/ (k-th iframe of the page, in document order).  test_page and test_view3d operate every
# control found and fail when one was found but not operated.

#: The parts of a matplotlib ``to_jshtml`` player, by the method its button calls (or the radio's value).
PLAYER_PARTS = {
    "slider": "frame slider",
    "slower": "button: decrease speed",
    "first_frame": "button: first frame",
    "previous_frame": "button: previous frame",
    "reverse_animation": "button: play backwards",
    "pause_animation": "button: pause",
    "play_animation": "button: play",
    "next_frame": "button: next frame",
    "last_frame": "button: last frame",
    "faster": "button: increase speed",
    "once": "repetition mode: once",
    "loop": "repetition mode: loop",
    "reflect": "repetition mode: reflect",
}
_CANVAS = "3-D view: a mouse drag turns it, the wheel zooms"

PAGE_CONTROLS: dict[str, dict[str, str]] = {
    "book/bricard_trihedral": {
        "view3d:canvas": _CANVAS,
        "view3d:branch": "select: branch of the motion",
        "view3d:phi1": "slider: input angle φ1",
    },
    "book/bricard_line_symmetric": {
        "view3d:canvas": _CANVAS,
        "view3d:branch": "select: branch k of the motion",
        "view3d:phi1": "slider: input angle φ1",
    },
    "book/homokinetic": {
        "view3d:canvas": _CANVAS,
        "view3d:beta": "slider: angle β between the shafts",
        "view3d:phi1": "slider: input angle φ1",
    },
    "book/tilings": {
        **{f"animation:{part}": what for part, what in PLAYER_PARTS.items()},
        "iframe#1/trimesh:canvas": "trimesh's viewer of the folded patch: a mouse drag turns it, the wheel zooms",
    },
}

#: Focusable things the theme and the toolchain put on every page, not the chapter's controls: code-cell
#: copy buttons, folds of hidden cells and solution dropdowns (<summary>), heading links, MathJax's
#: formula menu (mjx-container, tabindex 0), and blocks made focusable only so the keyboard can scroll
#: them (code <pre> and wide cell outputs, tabindex 0).
THEME_CONTROLS = (".copybtn, .toggle-button, summary, .headerlink, mjx-container, "
                  "pre[tabindex='0'], div.output[tabindex='0']")

_INVENTORY_JS = r"""([scopeSel, theme]) => {
  const scope = (scopeSel && document.querySelector(scopeSel)) || document.body;
  if (!scope) return [];
  const INTERACTIVE = 'input, select, button, textarea, canvas, video, audio, summary, [contenteditable], '
    + '[tabindex]:not([tabindex="-1"]), [onclick], [role=slider], [role=button], [role=spinbutton]';
  const out = [], names = new Set(), claimed = new Set();
  let k = 0;
  const tag = el => {
    if (!el.dataset.mlabId) el.dataset.mlabId = 'm' + (k++);
    return `[data-mlab-id="${el.dataset.mlabId}"]`;
  };
  const add = (name, what, kind, el, container) => {
    let n = name;
    for (let i = 2; names.has(n); i++) n = name + '#' + i;
    names.add(n);
    claimed.add(el);
    out.push({name: n, what: what, kind: kind, control: tag(el),
              container: container.id ? '#' + CSS.escape(container.id) : tag(container)});
  };
  const nth = (base, i, n) => n > 1 ? base + '#' + (i + 1) : base;
  const text = e => (e ? e.textContent : '').replace(/\s+/g, ' ').trim();
  // 3-D views
  const views = Array.from(scope.querySelectorAll('.mlab3d'));
  views.forEach((v, i) => {
    const p = nth('view3d', i, views.length);
    const canvas = v.querySelector('canvas.mlab3d-canvas');
    if (canvas) add(p + ':canvas', 'canvas ' + (canvas.getAttribute('aria-label') || ''), 'view3d', canvas, v);
    v.querySelectorAll('[data-key]').forEach(c => {
      const label = c.id ? v.querySelector(`label[for="${CSS.escape(c.id)}"]`) : null;
      add(p + ':' + c.dataset.key, (c.tagName === 'SELECT' ? 'select: ' : 'slider: ') + text(label), 'view3d', c, v);
    });
  });
  // trimesh's notebook viewer (scene_to_notebook): a document of its own in an iframe, its canvas on the body
  if (document.title.startsWith('trimesh')) {
    document.querySelectorAll('body > canvas').forEach(c =>
      add('trimesh:canvas', 'trimesh three.js viewer: a mouse drag turns it, the wheel zooms', 'trimesh', c, c));
  }
  // matplotlib jshtml players
  const players = Array.from(scope.querySelectorAll('div.animation'));
  players.forEach((a, i) => {
    const p = nth('animation', i, players.length);
    a.querySelectorAll('input.anim-slider').forEach(s => add(p + ':slider', 'frame slider', 'animation', s, a));
    a.querySelectorAll('button[onclick]').forEach(b => {
      const m = /\.(\w+)\(\)\s*;?\s*$/.exec(b.getAttribute('onclick'));
      add(p + ':' + (m ? m[1] : b.getAttribute('onclick')), 'button: ' + (b.title || text(b)), 'animation', b, a);
    });
    a.querySelectorAll('input[type=radio]').forEach(r => add(p + ':' + r.value, 'repetition mode', 'animation', r, a));
  });
  // ipywidgets: the whole widget is one control (its readout and buttons are parts of it)
  const view = el => el.closest('.widget-subarea') || el.closest('.cell_output') || el.parentElement;
  for (const [cls, kind] of [['widget-slider', 'slider'], ['widget-toggle-buttons', 'toggle'],
                             ['widget-dropdown', 'dropdown'], ['widget-checkbox', 'checkbox']]) {
    scope.querySelectorAll('.' + cls).forEach(el => {
      add(`widget:${kind}:${text(el.querySelector('.widget-label')) || '(no label)'}`, kind, kind, el, view(el));
      el.querySelectorAll('*').forEach(x => claimed.add(x));
    });
  }
  // anything else a reader can operate is unknown to this test, hence unlisted
  scope.querySelectorAll(INTERACTIVE).forEach(el => {
    if (claimed.has(el) || el.closest(theme) || el.closest('.jp-OutputArea-prompt')) return;
    out.push({name: 'unknown:' + el.outerHTML.slice(0, 160), what: 'a control this test does not know',
              kind: 'unknown', control: tag(el), container: tag(el)});
  });
  return out;
}"""


def _frames(page: Page) -> list[tuple[str, Frame]]:
    """Every frame of the page, the main frame first, each with the prefix of its control names."""
    main = page.main_frame
    return [("", main)] + [(f"iframe#{k}/", f) for k, f in enumerate((f for f in page.frames if f is not main), 1)]


def _where(prefix: str, frame: Frame) -> str:
    return f"in {prefix.rstrip('/')} ({frame.url[:80]}): " if prefix else ""


def _settle(frame: Frame, prefix: str, problems: list[str]) -> None:
    """Wait until the widgets are rendered, the 3-D views have started and the players are made."""
    for what, js in [
        ("ipywidgets views were not rendered",
         """sel => Array.from(document.querySelectorAll(sel)).every(s => {
              const p = s.previousElementSibling;
              return p && p.classList.contains('widget-subarea') && p.childElementCount > 0; })"""),
        ("a 3-D view did not finish starting",
         "() => Array.from(document.querySelectorAll('.mlab3d')).every(v => v.dataset.ready)"),
        # trimesh's viewer makes its TrackballControls (a global) once the scene is loaded
        ("trimesh's viewer did not load its scene",
         "() => !document.title.startsWith('trimesh') || (typeof controls !== 'undefined' && !!controls)"),
        ("an animation player did not show its first frame",
         "() => Array.from(document.querySelectorAll('div.animation img')).every(i => i.getAttribute('src'))"),
    ]:
        try:
            frame.wait_for_function(js, arg=WIDGET_VIEW, timeout=90_000)
        except PlaywrightTimeoutError:
            problems.append(f"{_where(prefix, frame)}{what} within 90 s")


def _inventory(page: Page) -> list[dict]:
    """The controls of every frame: name (with its frame's prefix), what, kind, selectors, frame."""
    found = []
    for prefix, frame in _frames(page):
        scope = "article" if frame is page.main_frame else "body"
        for c in frame.evaluate(_INVENTORY_JS, [scope, THEME_CONTROLS]):
            found.append({**c, "name": prefix + c["name"], "prefix": prefix, "frame": frame})
    return found


# --------------------------------------------------------------------------- operating controls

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


def _pixels(locator) -> str:
    """SHA-1 of the element's screenshot without its outermost pixel rows and columns.

    At a fractional position the screenshot takes one more row or column, blended with the
    neighbour (for a player's image: its slider, which moves when operated); that row alone
    would make a dead control look alive.
    """
    import io

    from PIL import Image

    shot = Image.open(io.BytesIO(locator.screenshot(animations="disabled"))).convert("RGB")
    w, h = shot.size
    if w < 3 or h < 3:
        raise AssertionError(f"element too small to compare by pixels: {w} x {h} px")
    return hashlib.sha1(shot.crop((1, 1, w - 1, h - 1)).tobytes()).hexdigest()


_PIN_JS = ("e => { const y = e.getBoundingClientRect().top + window.scrollY;"
           " window.scrollTo(0, Math.max(0, Math.round(y - 80))); }")


def _pin(frame: Frame, selector: str) -> None:
    """Scroll the element to 80 px below the top of its frame, and each iframe holding it likewise."""
    frame.locator(selector).first.evaluate(_PIN_JS)
    while frame.parent_frame is not None:
        frame.frame_element().evaluate(_PIN_JS)  # the <iframe> element, in its parent's document
        frame = frame.parent_frame


def _signature(frame: Frame, container_sel: str, control_sel: str) -> dict:
    if not frame.evaluate("() => !!window.__mlabSignature"):  # a frame not seen before, or reloaded
        frame.evaluate(_VISIBLE_JS)
    sig = json.loads(
        frame.evaluate(
            "([a, b]) => window.__mlabSignature(document.querySelector(a), document.querySelector(b))",
            [container_sel, control_sel],
        )
    )
    # the rendered pixels of every visible image (a widget image gets a new blob: src for the same picture),
    # once each is decoded and painted, with the container at the same place in the viewport each time
    # (a screenshot of a half-updated image, or one taken at another sub-pixel offset after operating a
    # control scrolled the page, would differ from the last and make a dead control pass)
    _pin(frame, container_sel)
    frame.evaluate("""sel => Promise.all(Array.from(document.querySelectorAll(sel + ' img'))
                         .map(i => i.decode().catch(() => null)))
                       .then(() => new Promise(r => requestAnimationFrame(() => requestAnimationFrame(r))))""",
                   container_sel)
    imgs = frame.locator(container_sel + " img")
    sig["pixels"] = [_pixels(imgs.nth(k))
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


def _wait_changed(frame: Frame, container: str, control: str, before: dict, timeout: float = 5.0) -> dict:
    deadline = time.monotonic() + timeout
    while True:
        after = _signature(frame, container, control)
        if _changed(before, after) or time.monotonic() > deadline:
            return after
        frame.wait_for_timeout(100)


def _operate_widget(frame: Frame, c: dict) -> list[str]:
    """Operate one widget control like a reader; return problems."""
    control, container, name = c["control"], c["container"], c["name"]
    keyboard = frame.page.keyboard
    before = _signature(frame, container, control)
    if c["kind"] == "slider":
        handle = frame.locator(control + " .noUi-handle").first
        now = handle.get_attribute("aria-valuenow")
        handle.focus()
        keyboard.press("ArrowRight")
        if handle.get_attribute("aria-valuenow") == now:  # at its maximum
            keyboard.press("ArrowLeft")
        if handle.get_attribute("aria-valuenow") == now:
            return [f"{name}: the slider did not move with the arrow keys"]
    elif c["kind"] == "toggle":
        buttons = frame.locator(control + " button:not(.mod-active)")
        if buttons.count() == 0:
            return [f"{name}: the toggle buttons have nothing to switch to"]
        buttons.first.click()
    elif c["kind"] == "dropdown":
        select = frame.locator(control + " select")
        options = select.locator("option")
        current = select.evaluate("s => s.selectedIndex")
        if options.count() < 2:
            return [f"{name}: the dropdown has fewer than two options"]
        select.select_option(index=1 if current == 0 else 0)
    elif c["kind"] == "checkbox":
        frame.locator(control + " input").first.click()
    else:
        raise ValueError(f"{name}: no way to operate a widget of kind {c['kind']!r}")
    after = _wait_changed(frame, container, control, before)
    if not _changed(before, after):
        return [f"{name}: operating it did not change what is shown "
                f"(before: {_short(before)}; after: {_short(after)})"]
    return []


def _operate_animation(frame: Frame, root: str, label: str) -> tuple[list[str], set[str]]:
    """Every part of a matplotlib jshtml player works; return problems and the parts operated.

    The frame slider and the frame buttons must change the picture's pixels, pause must stop it,
    the speed buttons must change the player's interval, and each repetition mode must do what it
    says at the last frame (once: stop there; loop: go on from the first; reflect: play backwards).
    """
    problems: list[str] = []
    done: set[str] = set()
    slider = frame.locator(root + " input.anim-slider")
    if slider.count() != 1:
        return [f"{label}: no frame slider"], done
    frames = int(slider.get_attribute("max") or 0) + 1
    if frames < 3:
        return [f"{label}: fewer than three frames"], done
    # Icons are drawn by the theme's Font Awesome (animation_html dropped the CDN link).
    no_icon = frame.evaluate(
        "r => Array.from(document.querySelectorAll(r + ' button')).filter(b => !b.querySelector('svg')).length",
        root,
    )
    if no_icon:
        problems.append(f"{label}: {no_icon} buttons without an icon "
                        f"(use mobilitylab.notebook.animation.animation_html)")
    anim = frame.evaluate("r => document.querySelector(r + ' button[onclick]').getAttribute('onclick').split('.')[0]",
                          root)
    state = ("n => { const a = window[n]; "
             "return {frame: a.current_frame, direction: a.direction, interval: a.interval}; }")
    buttons_sel = root + " .anim-buttons"

    def button(name):
        return frame.locator(root + f' button[onclick$=".{name}()"]')

    def to_frame(k):
        slider.evaluate(f"s => {{ s.value = {k}; s.dispatchEvent(new Event('input')); }}")
        frame.wait_for_timeout(50)

    def check(part, act, settle=None):
        to_frame(frames // 2)
        before = _signature(frame, root, buttons_sel)
        act()
        after = _wait_changed(frame, root, buttons_sel, before)
        if settle:
            settle()
        if not _changed(before, after):
            problems.append(f"{label}:{part}: operating it did not change the frame's pixels")
        done.add(part)

    def key_right():
        slider.focus()
        frame.page.keyboard.press("ArrowRight")

    check("slider", key_right)
    pause = button("pause_animation")
    for name in ("first_frame", "previous_frame", "next_frame", "last_frame", "play_animation", "reverse_animation"):
        if button(name).count() != 1:
            problems.append(f"{label}:{name}: no such button")
            continue
        check(name, button(name).click, settle=pause.click if name.endswith("animation") else None)
    # Pause must stop the motion.
    button("play_animation").click()
    pause.click()
    frame.wait_for_timeout(200)
    held = _signature(frame, root, buttons_sel)
    frame.wait_for_timeout(600)
    if _changed(held, _signature(frame, root, buttons_sel)):
        problems.append(f"{label}:pause_animation: pause did not stop it")
    done.add("pause_animation")
    # Speed: each button changes the interval between frames (by 1/0.7 and 0.7 in matplotlib).
    for name, slower in (("slower", True), ("faster", False)):
        before = frame.evaluate(state, anim)["interval"]
        button(name).click()
        after = frame.evaluate(state, anim)["interval"]
        if not (after > before if slower else after < before):
            problems.append(f"{label}:{name}: the interval went from {before} to {after} ms")
        done.add(name)
    # Repetition modes, each started at the last frame.
    last_pixels = None
    for mode, ended in (("once", "a.direction === 0"),
                        ("loop", f"a.direction === 1 && a.current_frame < {frames - 1}"),
                        ("reflect", f"a.direction === -1 && a.current_frame < {frames - 1}")):
        frame.locator(root + f" input[type=radio][value={mode}]").check()
        done.add(mode)
        if frame.evaluate("n => window[n].get_loop_state()", anim) != mode:
            problems.append(f"{label}:{mode}: choosing it did not set the repetition mode")
            continue
        button("last_frame").click()
        if last_pixels is None:
            last_pixels = _signature(frame, root, buttons_sel)["pixels"]
        button("play_animation").click()
        try:
            frame.wait_for_function(f"n => {{ const a = window[n]; return {ended}; }}", arg=anim, timeout=10_000)
        except PlaywrightTimeoutError:
            problems.append(f"{label}:{mode}: played from the last frame, the player shows "
                            f"{frame.evaluate(state, anim)}")
        pause.click()
        pixels = _signature(frame, root, buttons_sel)["pixels"]
        if (pixels == last_pixels) != (mode == "once"):
            problems.append(f"{label}:{mode}: the picture {'left' if mode == 'once' else 'stayed on'} the last frame")
    return problems, done


def _operate_canvas(frame: Frame, c: dict) -> list[str]:
    """A three.js canvas with mouse controls (trimesh's viewer): a drag and the wheel change its pixels."""
    name, mouse = c["name"], frame.page.mouse
    canvas = frame.locator(c["control"])
    canvas.scroll_into_view_if_needed()
    box = canvas.bounding_box()  # in the page's viewport, also inside an iframe
    if box is None or box["width"] < 300 or box["height"] < 200:
        return [f"{name}: canvas too small or hidden: {box}"]

    def pixels():
        frame.wait_for_timeout(150)  # let the render after the last event reach the screen
        return _pixels(canvas)

    problems = []
    before = pixels()
    cx, cy = box["x"] + box["width"] / 2, box["y"] + box["height"] / 2
    mouse.move(cx, cy)
    mouse.down()
    mouse.move(cx + 120, cy + 40, steps=10)
    mouse.up()
    turned = pixels()
    if turned == before:
        problems.append(f"{name}: a mouse drag did not change the picture")
    mouse.move(cx, cy)
    mouse.wheel(0, -400)
    if pixels() == turned:
        problems.append(f"{name}: the mouse wheel did not zoom")
    return problems


def _check_frames(page: Page, source: Path | None, problems: list[str]) -> tuple[list[dict], set[str]]:
    """Math, images and the widget and player controls of every frame of a loaded page.

    Returns the controls found (:func:`_inventory`) and the names of those operated; 3-D views are
    left to :func:`_exercise_view`.  ``source``: the page's source, whose math must be on the page.
    """
    for prefix, frame in _frames(page):
        _settle(frame, prefix, problems)
    for prefix, frame in _frames(page):
        where = _where(prefix, frame)
        frame.evaluate(_VISIBLE_JS)
        # --- math
        has_mathjax = frame.evaluate("() => !!(window.MathJax && window.MathJax.startup)")
        if has_mathjax:
            frame.evaluate("() => MathJax.startup.promise.then(() => true)")
        n_math, n_untypeset, n_mjx = frame.evaluate(
            "() => [document.querySelectorAll('.math').length,"
            " Array.from(document.querySelectorAll('.math')).filter(e => !e.querySelector('mjx-container')).length,"
            " document.querySelectorAll('mjx-container').length]"
        )
        if n_math and not has_mathjax:
            problems.append(f"{where}page has math but MathJax did not load")
        if n_untypeset:
            problems.append(f"{where}{n_untypeset} of {n_math} math elements were not typeset")
        if frame is page.main_frame and source is not None and source_has_math(source) and n_mjx == 0:
            problems.append("the source has math but no MathJax output is on the page")
        raw = frame.evaluate(
            r"""() => {
              const main = (document.querySelector('article') || document.body).cloneNode(true);
              main.querySelectorAll('pre, code, script, style, textarea, mjx-container, .highlight')
                  .forEach(e => e.remove());
              const t = main.textContent;
              return ['\\(', '\\)', '\\[', '\\]', '$$', '\\begin{'].filter(d => t.includes(d));
            }"""
        )
        if raw:
            problems.append(f"{where}raw TeX visible in the text: {raw}")
        # --- images
        broken = frame.evaluate(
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
            problems.append(f"{where}images not loaded: {broken}")

    # --- controls: operate every widget and every player, in whichever frame it is
    found = _inventory(page)
    operated: set[str] = set()
    players: dict[tuple[str, str], list[dict]] = {}
    for c in found:
        if c["kind"] == "unknown":
            problems.append(f"{c['name']}: a control of a kind this test does not operate")
        elif c["kind"] == "animation":
            players.setdefault((c["prefix"], c["container"]), []).append(c)
        elif c["kind"] == "trimesh":
            problems.extend(_operate_canvas(c["frame"], c))
            operated.add(c["name"])
        elif c["kind"] != "view3d":
            problems.extend(_operate_widget(c["frame"], c))
            operated.add(c["name"])
    for (prefix, root), parts in players.items():
        label = parts[0]["name"].rsplit(":", 1)[0]
        more, done = _operate_animation(parts[0]["frame"], root, label)
        problems.extend(more)
        operated |= {f"{label}:{part}" for part in done}
    print(f"operated {sorted(operated)}")
    return found, operated


# --------------------------------------------------------------------------- tests

PAGES = toc_files(BOOK)


def test_control_list_names_pages():
    """PAGE_CONTROLS names only pages of the toc, and the 3-D view ranges only pages with a 3-D view."""
    unknown = set(PAGE_CONTROLS) - set(PAGES)
    assert not unknown, f"PAGE_CONTROLS lists pages not in _toc.yml: {sorted(unknown)}"
    assert set(VIEW3D_PAGES) == set(VIEW3D_DOCS), (
        f"VIEW3D_PAGES {sorted(VIEW3D_PAGES)} must give the phi1 range of exactly the pages whose PAGE_CONTROLS "
        f"have a 3-D view {VIEW3D_DOCS}")


@pytest.mark.parametrize("docname", PAGES)
def test_controls_listed(docname: str, browser: Browser, base_url: str):
    """The page has every control PAGE_CONTROLS lists for it, and no other (in every frame)."""
    problems: list[str] = []
    context, page = _offline_page(browser, base_url, problems)
    _watch(page, problems)
    try:
        page.goto(base_url + docname + ".html", wait_until="load", timeout=60_000)
        page.wait_for_load_state("networkidle", timeout=60_000)
        for prefix, frame in _frames(page):
            _settle(frame, prefix, problems)
        found = {c["name"]: c["what"] for c in _inventory(page)}
    finally:
        context.close()
    print(f"{docname}: controls {sorted(found)}")
    listed = PAGE_CONTROLS.get(docname, {})
    for name, what in listed.items():
        if name not in found:
            problems.append(f"control {name!r} ({what}) is missing: PAGE_CONTROLS lists it for this page")
    for name, what in found.items():
        if name not in listed:
            problems.append(f"control {name!r} ({what}) is on the page but not in PAGE_CONTROLS[{docname!r}] "
                            f"(tests/test_browser.py): list it, or remove it from the chapter")
    assert not problems, f"{docname}:\n  " + "\n  ".join(problems)


@pytest.mark.parametrize("docname", PAGES)
def test_page(docname: str, browser: Browser, base_url: str, html_dir: Path):
    source = source_of(docname)
    assert (html_dir / (docname + ".html")).exists(), f"{docname}.html was not built"
    problems: list[str] = []
    context, page = _offline_page(browser, base_url, problems)
    _watch(page, problems)
    try:
        response = page.goto(base_url + docname + ".html", wait_until="load", timeout=60_000)
        assert response is not None and response.status == 200
        page.wait_for_load_state("networkidle", timeout=60_000)

        # The allowed THEBE_JS_URL error is harmless only if every copy is identical.
        thebe = page.evaluate(
            "() => Array.from(document.scripts).filter(s => s.text.includes('const THEBE_JS_URL'))"
            ".map(s => s.text.trim())"
        )
        assert len(set(thebe)) <= 1, f"differing THEBE_JS_URL scripts: {thebe}"

        assert page.locator("article h1, main h1").count() >= 1, "page has no title"

        found, operated = _check_frames(page, source, problems)
        for c in found:
            if c["kind"] not in ("view3d", "unknown") and c["name"] not in operated:
                problems.append(f"{c['name']} ({c['what']}) was found but not operated by this test")
        for name, what in PAGE_CONTROLS.get(docname, {}).items():  # the 3-D views are test_view3d's
            if not _is_view3d(name) and name not in operated:
                problems.append(f"{name} ({what}) is listed in PAGE_CONTROLS but was not operated")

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
# The chapters with a 3-D view (mobilitylab.notebook.viewer3d): on the built site, with every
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


def _is_view3d(name: str) -> bool:
    """Whether a control name of PAGE_CONTROLS belongs to a 3-D view (``[iframe#k/]view3d[#n]:part``)."""
    return name.split("/")[-1].split(":")[0].split("#")[0] == "view3d"


#: The pages whose listed controls include a 3-D view.
VIEW3D_DOCS = [d for d, listed in PAGE_CONTROLS.items() if any(_is_view3d(n) for n in listed)]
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
            problems.append(f"request outside the site (blocked; the book must work offline): {r.request.url}")
            r.abort()

    context.route("**/*", route)
    return context


def _watch(page: Page, problems: list[str]) -> None:
    """Failed requests, HTTP errors, JavaScript and console errors of the page and all its frames."""
    page.on("requestfailed", lambda r: problems.append(f"failed request {r.url}: {r.failure}"))
    page.on("response", lambda r: r.status >= 400 and problems.append(f"HTTP {r.status} for {r.url}"))
    page.on("pageerror", lambda e: None if any(p.search(str(e.message)) for p in ALLOWED_PAGE_ERRORS)
            else problems.append(f"JavaScript error: {e.message}"))
    page.on("console", lambda m: None if m.type != "error" or any(p.search(m.text) for p in ALLOWED_CONSOLE_ERRORS)
            else problems.append(f"console error: {m.text} at {m.location.get('url')}"))


def _canvas_pixels(frame: Frame, root: str) -> bytes:
    frame.wait_for_timeout(150)  # let the render after the last event reach the screen
    return _pixels(frame.locator(root + " canvas.mlab3d-canvas"))


def _exercise_view(frame: Frame, root: str, phi1_range=None, tol=0.0, wraps=False) -> tuple[list[str], set[str]]:
    """Drag, zoom and every control of one 3-D view; return problems and the parts operated
    (``canvas`` and the keys of the controls)."""
    problems: list[str] = []
    done: set[str] = set()
    mouse, keyboard = frame.page.mouse, frame.page.keyboard
    frame.wait_for_selector(root + "[data-ready]", timeout=90_000)
    ready = frame.get_attribute(root, "data-ready")
    if ready != "true":
        return [f"{root}: the 3-D view did not start: {frame.text_content(root + ' .mlab3d-status')!r}"], done
    data = json.loads(frame.text_content(root + " script.mlab3d-data"))
    canvas = frame.locator(root + " canvas.mlab3d-canvas")
    box = canvas.bounding_box()
    if box is None or box["width"] < 400 or box["height"] < 300:
        return [f"{root}: canvas too small or hidden: {box}"], done
    canvas.scroll_into_view_if_needed()
    box = canvas.bounding_box()  # in the page's viewport, also for a view inside an iframe

    # --- the labels: body numbers and joint names are on the picture, readable
    labels = frame.evaluate(
        """r => Array.from(document.querySelectorAll(r + ' .mlab3d-label')).filter(e => e.style.display !== 'none')
                .map(e => [e.className, e.textContent, parseFloat(getComputedStyle(e).fontSize)])""", root)
    bodies = {t for c, t, _ in labels if "mlab3d-body" in c}
    joints = [t for c, t, _ in labels if "mlab3d-joint" in c]
    if len(bodies) < 4 or len(joints) < 2:
        problems.append(f"{root}: body numbers {sorted(bodies)} and joint labels {joints} on the view are too few")
    small = [t for _, t, px in labels if px < 14]
    if small:
        problems.append(f"{root}: labels below 14 px: {small}")
    readout_px = frame.evaluate(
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
    before = _canvas_pixels(frame, root)
    state0 = frame.eval_on_selector(root, _VIEW_STATE_JS)
    cx, cy = box["x"] + box["width"] / 2, box["y"] + box["height"] / 2
    mouse.move(cx, cy)
    mouse.down()
    mouse.move(cx + 160, cy + 50, steps=10)
    mouse.up()
    turned = _canvas_pixels(frame, root)
    state1 = frame.eval_on_selector(root, _VIEW_STATE_JS)
    if turned == before:
        problems.append(f"{root}: a mouse drag did not change the picture")
    if state1["camera"] == state0["camera"]:
        problems.append(f"{root}: a mouse drag did not move the camera")
    if state1["frame"] != state0["frame"]:
        problems.append(f"{root}: a mouse drag changed the pose")
    # --- the wheel zooms
    mouse.move(cx, cy)
    mouse.wheel(0, -400)
    zoomed = _canvas_pixels(frame, root)
    if zoomed == turned:
        problems.append(f"{root}: the mouse wheel did not zoom")
    state1 = frame.eval_on_selector(root, _VIEW_STATE_JS)
    done.add("canvas")

    # --- every control re-poses the bodies, the camera stays, the readout and the plot follow
    last = zoomed
    for c in data["controls"]:
        sel = f'{root} [data-key="{c["key"]}"]'
        control = frame.locator(sel)
        if control.count() != 1:
            problems.append(f"{root}: control {c['key']!r} of the view's data has {control.count()} inputs on the page")
            continue
        text0 = control.get_attribute("aria-valuetext") or ""
        if c["kind"] == "select":
            current = control.evaluate("s => s.selectedIndex")
            control.select_option(index=0 if current else 1)
        else:
            control.focus()
            keyboard.press("ArrowRight")
            if control.get_attribute("aria-valuetext") == text0:  # at its maximum
                keyboard.press("ArrowLeft")
        text1 = control.get_attribute("aria-valuetext") or ""
        after = _canvas_pixels(frame, root)
        state2 = frame.eval_on_selector(root, _VIEW_STATE_JS)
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
        done.add(c["key"])
    return problems, done


def _exercise_views(page: Page, problems: list[str], phi1_range=None, tol=0.0, wraps=False) -> list[dict]:
    """Operate every 3-D view of every frame (:func:`_exercise_view`); a view control found on the page
    but not operated is a problem.  Returns the view controls found."""
    found = [c for c in _inventory(page) if c["kind"] == "view3d"]
    views: dict[tuple[str, str], list[dict]] = {}
    for c in found:
        views.setdefault((c["prefix"], c["container"]), []).append(c)
    for (prefix, root), parts in views.items():
        label = parts[0]["name"].rsplit(":", 1)[0]
        more, done = _exercise_view(parts[0]["frame"], root, phi1_range, tol, wraps)
        problems.extend(f"{label} {p}" for p in more)
        for c in parts:
            if c["name"].rsplit(":", 1)[1] not in done:
                problems.append(f"{c['name']} ({c['what']}) was found but not operated by this test")
    return found


@pytest.mark.parametrize("docname", [d for d in VIEW3D_DOCS if d in PAGES])
def test_view3d(docname: str, browser: Browser, base_url: str, html_dir: Path):
    """On the built site, offline: the 3-D view turns with the mouse and its sliders pose it (canvas pixels)."""
    html = (html_dir / (docname + ".html")).read_text(encoding="utf-8")
    assert 'class="mlab3d"' in html, f"{docname} has no 3-D view"
    problems: list[str] = []
    context, page = _offline_page(browser, base_url, problems)
    _watch(page, problems)
    try:
        page.goto(base_url + docname + ".html", wait_until="load", timeout=60_000)
        for prefix, frame in _frames(page):
            _settle(frame, prefix, problems)
        phi1_range, tol, wraps = VIEW3D_PAGES[docname]
        found = _exercise_views(page, problems, phi1_range, tol, wraps)
        assert found, f"{docname}: no 3-D view control found on the page"
        if docname == "book/homokinetic":
            page.reload(wait_until="load")
            root = page.evaluate("() => '#' + document.querySelector('.mlab3d').id")
            page.wait_for_selector(root + "[data-ready]", timeout=90_000)
            readout = page.eval_on_selector(root, _VIEW_STATE_JS)["readout"]
            angles = [float(t.split("=")[-1].strip(" °").replace("\u2212", "-")) for t in readout if t.startswith("φ2")]
            beta = page.get_attribute(root + ' [data-key="beta"]', "aria-valuetext")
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
        more, done = _exercise_view(page.main_frame, root)
        problems.extend(more)
        if done != {"canvas", "branch", "phi1"}:
            problems.append(f"operated {sorted(done)}, not the canvas, branch and phi1")
    finally:
        context.close()
    assert not problems, "in Jupyter:\n  " + "\n  ".join(problems)


# --------------------------------------------------------------------------- the checks reach into iframes
#
# No chapter renders into an iframe today; these prove that when one does, the page checks see inside it.

SELFTEST = "http://mlab-selftest.invalid/"


def _selftest_player(moving: bool) -> str:
    """A 4-frame jshtml player (a dot that moves, or a still one), its icons as inline SVG."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.animation import FuncAnimation

    from mobilitylab.notebook.animation import animation_html

    fig, ax = plt.subplots(figsize=(2, 2), dpi=60)
    ax.set_xlim(0, 4)
    ax.set_ylim(0, 1)
    (dot,) = ax.plot([0.5], [0.5], "o", ms=12)

    def draw(k):
        dot.set_xdata([0.5 + k * moving])
        return [dot]

    html = animation_html(FuncAnimation(fig, draw, frames=4), default_mode="loop").data
    plt.close(fig)
    return re.sub(r'(<i class="fa [^"]*">)', r'\1<svg width="8" height="8"></svg>', html)


def test_checks_reach_into_iframes(browser: Browser):
    """A page whose iframe holds a 3-D view, a working player, a player whose frames are all alike,
    a broken image and a JavaScript error: each is found in the iframe and judged there."""
    from mobilitylab.notebook import viewer3d
    from mobilitylab.viz import threejs

    inner = ("<html><head><meta charset='utf-8'></head><body style='width: 900px'>"
             + _selftest_player(True) + _selftest_player(False)
             + viewer3d.library_html() + viewer3d.view_html(threejs.trihedral_view(step_deg=30.0))
             + "<img src='missing.png' alt='broken on purpose'>"
             + "<script>throw new Error('self-test error in the iframe')</script></body></html>")
    site = {SELFTEST + "index.html": "<html><head><meta charset='utf-8'></head><body><article><h1>Self-test</h1>"
                                     "<iframe src='inner.html' style='width: 1000px; height: 2400px'></iframe>"
                                     "</article></body></html>",
            SELFTEST + "inner.html": inner}
    problems: list[str] = []
    context = browser.new_context(viewport={"width": 1280, "height": 1000})

    def route(r):
        url = r.request.url
        if url in site:
            r.fulfill(status=200, content_type="text/html; charset=utf-8", body=site[url])
        elif url.startswith(SELFTEST):
            r.fulfill(status=404, body="")
        else:
            problems.append(f"request outside the site (blocked): {url}")
            r.abort()

    context.route("**/*", route)
    page = context.new_page()
    _watch(page, problems)
    try:
        page.goto(SELFTEST + "index.html", wait_until="load", timeout=60_000)
        found, operated = _check_frames(page, None, problems)
        view_problems: list[str] = []
        views = _exercise_views(page, view_problems)
    finally:
        context.close()
    names = {c["name"] for c in found}
    expected = ({f"iframe#1/animation#{k}:{part}" for k in (1, 2) for part in PLAYER_PARTS}
                | {"iframe#1/view3d:canvas", "iframe#1/view3d:branch", "iframe#1/view3d:phi1"})
    assert names == expected, f"controls found in the iframe: {sorted(names)}"
    assert {c["name"] for c in views} == {n for n in expected if "view3d" in n}
    assert operated == {n for n in expected if "animation" in n}, f"operated {sorted(operated)}"
    assert not view_problems, "the 3-D view in the iframe:\n  " + "\n  ".join(view_problems)
    text = "\n".join(problems)
    assert "JavaScript error: self-test error in the iframe" in text, text
    assert re.search(r"in iframe#1 \(http://mlab-selftest\.invalid/inner\.html\): images not loaded: "
                     r"\['http://mlab-selftest\.invalid/missing\.png'\]", text), text
    assert "iframe#1/animation#1" not in text, f"the moving player failed:\n{text}"
    # the still player: every part that should change the picture is caught (speed, pause and "once" hold)
    dead = {m.group(1) for m in re.finditer(r"iframe#1/animation#2:(\w+): ", text)}
    assert dead == {"slider", "first_frame", "previous_frame", "next_frame", "last_frame",
                    "play_animation", "reverse_animation", "loop", "reflect"}, text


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
    assert m["text"] > 0, f"{docname}: no visible text in the article"
    share = m["code"] / m["text"]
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
