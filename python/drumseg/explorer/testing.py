"""Driving the explorer in a real browser (its tests, bench/bench_explore.py): a server, a headless chromium.

The server is ``python -m drumseg explore --port N --no-browser`` in a subprocess on
127.0.0.1; the browser is Debian's chromium driven by selenium through the system
chromedriver (``Service(executable_path=...)``: selenium-manager never downloads anything).
Chromium resolves every host but 127.0.0.1 to nothing (``--host-resolver-rules``), so the page
can talk to nothing else.
"""

from __future__ import annotations

__all__ = ["server", "chromium", "open_page", "wait_for", "until", "text", "element", "metrics", "model_value",
           "set_model_value", "figure_png", "figure_frame", "free_port", "click_button", "start_map", "slider_handle",
           "source_data", "select_tab", "click_checkbox", "slider_text", "slider_range", "overflow",
           "percolation_profile", "CHROMEDRIVER", "CHROMIUM"]

import contextlib
import os
import socket
import subprocess
import sys
import time

CHROMEDRIVER = "/usr/bin/chromedriver"
CHROMIUM = "/usr/bin/chromium"
#: Finds an element through the page's shadow roots (bokeh renders widgets inside them).
DEEP_QUERY = """
window.deep = function(root, sel) {
  const r = root.querySelector(sel); if (r) return r;
  for (const el of root.querySelectorAll('*')) {
    if (el.shadowRoot) { const f = window.deep(el.shadowRoot, sel); if (f) return f; }
  }
  return null;
};
"""


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def _wait_port(port: int, proc: subprocess.Popen, timeout: float) -> None:
    end = time.monotonic() + timeout
    while time.monotonic() < end:
        if proc.poll() is not None:
            raise RuntimeError(f"drumseg explore exited with {proc.returncode}: {proc.stderr.read()}")
        with contextlib.suppress(OSError), socket.create_connection(("127.0.0.1", port), timeout=0.5):
            return
        time.sleep(0.2)
    raise TimeoutError(f"drumseg explore did not listen on 127.0.0.1:{port} within {timeout} s")


@contextlib.contextmanager
def server(timeout: float = 40.0, while_starting=None):
    """``drumseg explore`` on a free port of 127.0.0.1; yields its URL, stops it afterwards.

    ``while_starting()``, if given, runs while the server starts (e.g. start the browser), and
    the context yields (URL, its result).
    """
    port = free_port()
    env = dict(os.environ, PYTHONUNBUFFERED="1")
    proc = subprocess.Popen([sys.executable, "-m", "drumseg", "explore", "--port", str(port), "--no-browser"],
                            stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True, env=env)
    try:
        extra = while_starting() if while_starting is not None else None
        _wait_port(port, proc, timeout)
        url = f"http://127.0.0.1:{port}/"
        yield url if while_starting is None else (url, extra)
    finally:
        proc.terminate()
        try:
            proc.wait(10)
        except subprocess.TimeoutExpired:
            proc.kill()
            proc.wait(10)
        proc.stderr.close()


def chromium(width: int = 1400, height: int = 1000):
    """A headless chromium (selenium.webdriver.Chrome) that reaches only 127.0.0.1."""
    from selenium import webdriver
    from selenium.webdriver.chrome.service import Service

    opts = webdriver.ChromeOptions()
    opts.binary_location = CHROMIUM
    for a in ("--headless=new", "--no-sandbox", "--disable-gpu", "--disable-dev-shm-usage",
              f"--window-size={width},{height}", "--host-resolver-rules=MAP * ~NOTFOUND , EXCLUDE 127.0.0.1",
              "--no-first-run", "--disable-extensions", "--disable-background-networking"):
        opts.add_argument(a)
    driver = webdriver.Chrome(service=Service(executable_path=CHROMEDRIVER), options=opts)
    driver.set_page_load_timeout(30)
    driver.set_script_timeout(30)
    return driver


def open_page(driver, url: str, timeout: float = 30.0) -> None:
    """Load the page and wait until the metrics are on it."""
    driver.get(url)
    wait_for(driver, "return !!(window.Bokeh && Bokeh.documents.length)", timeout)
    driver.execute_script(DEEP_QUERY)
    wait_for(driver, "const e = window.deep(document, '#metric-index'); return e && e.textContent", timeout)


def wait_for(driver, script: str, timeout: float = 20.0, *args):
    """Run ``script`` until it returns something true; return that (TimeoutError otherwise)."""
    end = time.monotonic() + timeout
    while True:
        value = driver.execute_script(script, *args)
        if value:
            return value
        if time.monotonic() > end:
            raise TimeoutError(f"timed out after {timeout} s waiting for: {script}")
        time.sleep(0.1)  # a deep query walks every shadow root: poll gently, not to slow the page down


def until(condition, timeout: float = 20.0, what: str = "a condition"):
    """Call ``condition()`` until it returns something true; return that (TimeoutError otherwise)."""
    end = time.monotonic() + timeout
    while True:
        value = condition()
        if value:
            return value
        if time.monotonic() > end:
            raise TimeoutError(f"timed out after {timeout} s waiting for {what}")
        time.sleep(0.1)


def text(driver, selector: str) -> str:
    """textContent of the first element matching selector (through shadow roots)."""
    return driver.execute_script("const e = window.deep(document, arguments[0]); return e ? e.textContent : null;",
                                 selector)


def element(driver, selector: str):
    return driver.execute_script("const e = window.deep(document, arguments[0]); return e;", selector)


#: JS: the widget model titled arguments[0] whose view is on the page (a layout change leaves
#: the replaced models in the document, without a view).
_LIVE_MODEL = """
const live = [];
for (const m of Bokeh.documents[0]._all_models.values()) {
  if (m.title !== arguments[0] || !('value' in m)) continue;
  const v = Bokeh.index.find_one(m);
  if (v && v.el && v.el.isConnected) live.push(m);
}
if (live.length !== 1) throw new Error(live.length + ' widgets on the page titled ' + arguments[0]);
const m = live[0];
"""


def model_value(driver, title: str):
    """The value of the widget titled ``title`` on the page (a slider's exact float)."""
    return driver.execute_script(_LIVE_MODEL + "return m.value;", title)


def set_model_value(driver, title: str, value) -> None:
    """Set a widget's value in the browser, as a user's change (synchronised to the server)."""
    driver.execute_script(_LIVE_MODEL + "m.value = arguments[1];", title, value)


def figure_png(driver, name: str) -> str:
    """The rendered canvas of the bokeh figure called ``name``, as a data URL."""
    return driver.execute_script(
        "const m = Bokeh.documents[0].get_model_by_name(arguments[0]); const v = Bokeh.index.find_one(m);"
        " return v.canvas_view.compose().canvas.toDataURL();", name)


def figure_frame(driver, name: str):
    """(left, top, width, height) of the figure's data frame in page pixels, and its ranges."""
    return driver.execute_script(
        "const m = Bokeh.documents[0].get_model_by_name(arguments[0]); const v = Bokeh.index.find_one(m);"
        " const r = v.el.getBoundingClientRect(); const b = v.frame.bbox;"
        " return [r.left + b.left, r.top + b.top, b.width, b.height,"
        "         m.x_range.start, m.x_range.end, m.y_range.start, m.y_range.end];", name)


def click_button(driver, label: str) -> None:
    """Click the page's button whose text is ``label`` (a real DOM click)."""
    driver.execute_script(
        "function all(root, out) { for (const el of root.querySelectorAll('*')) {"
        "  if (el.tagName === 'BUTTON') out.push(el); if (el.shadowRoot) all(el.shadowRoot, out); } return out; }"
        " const b = all(document, []).find(e => e.textContent.trim() === arguments[0]);"
        " if (!b) throw new Error('no button ' + arguments[0]); b.click();", label)


def start_map(driver, tries: int = 5) -> None:
    """Click "compute map" until the page says the map started (its line leaves "no map yet").

    A click right after the Map tab is shown can reach the page before its button is wired to
    the server (seen on a quiet machine and on a busy one): it is then lost, and clicked again.
    """
    for _ in range(tries):
        click_button(driver, "compute map")
        try:
            wait_for(driver, "const e = window.deep(document, '#map-text'); return e && "
                     "!e.textContent.includes('no map yet');", 4)
            return
        except TimeoutError:
            continue
    raise TimeoutError(f"the map did not start after {tries} clicks on 'compute map'")


def slider_handle(driver, name: str, timeout: float = 15.0):
    """The draggable handle of the slider of parameter ``name`` (keyboard arrows move it by one step)."""
    return wait_for(driver,
                    "const h = window.deep(document, '.slider-' + arguments[0]); if (!h) return null;"
                    " return (h.shadowRoot && window.deep(h.shadowRoot, '.noUi-handle')) || null;", timeout, name)


def metrics(driver) -> dict:
    """The metrics as shown on the page: {name: text} of every ``#metric-NAME`` cell."""
    return driver.execute_script(
        "const t = window.deep(document, '.metrics-table'); if (!t) return {}; const out = {};"
        " for (const td of t.querySelectorAll('td.metric')) out[td.id.slice(7)] = td.textContent; return out;")


def source_data(driver, figure: str, renderer: int, column: str) -> list:
    """A column of the data source of the figure's ``renderer``-th glyph renderer, as a list."""
    return driver.execute_script(
        "const m = Bokeh.documents[0].get_model_by_name(arguments[0]);"
        " const c = m.renderers[arguments[1]].data_source.data[arguments[2]];"
        " return Array.from(c, v => (v && v.length !== undefined) ? Array.from(v) : v);", figure, renderer, column)


def select_tab(driver, label: str) -> None:
    """Show the tab titled ``label`` (as a click on it would)."""
    driver.execute_script(
        "for (const m of Bokeh.documents[0]._all_models.values()) if (m.type.endsWith('Tabs')) {"
        "  const i = m.tabs.findIndex(t => t.title === arguments[0]); if (i >= 0) { m.active = i; return; } }"
        " throw new Error('no tab ' + arguments[0]);", label)


def click_checkbox(driver, label: str) -> None:
    """Click the checkbox labelled ``label`` (a real DOM click; bokeh keeps the input and its label
    text together in one shadow root)."""
    driver.execute_script(
        "function all(root, out) { for (const el of root.querySelectorAll('*')) {"
        "  if (el.tagName === 'INPUT' && el.type === 'checkbox') out.push(el);"
        "  if (el.shadowRoot) all(el.shadowRoot, out); } return out; }"
        " const c = all(document, []).find(e => e.getRootNode().textContent.includes(arguments[0]));"
        " if (!c) throw new Error('no checkbox ' + arguments[0]); c.click();", label)


def slider_text(driver, name: str) -> str:
    """The title of the slider of parameter ``name`` as shown, with its value (e.g. 'p: 14.27')."""
    return driver.execute_script(
        "const h = window.deep(document, '.slider-' + arguments[0]); if (!h) return null;"
        " const t = (h.shadowRoot || h).querySelector('.bk-slider-title'); return t ? t.textContent : null;", name)


def slider_range(driver, title: str):
    """(start, end) of the slider titled ``title`` on the page."""
    return driver.execute_script(_LIVE_MODEL + "return [m.start, m.end];", title)


def overflow(driver) -> dict:
    """How far the page reaches beyond the window: the document's scroll width, the window's
    width, and the largest right edge of any bokeh figure's view (page pixels)."""
    return driver.execute_script(
        "let right = 0; for (const m of Bokeh.documents[0]._all_models.values()) {"
        "  if (!m.type || !m.type.endsWith('Plot') && m.type !== 'Figure') continue;"
        "  const v = Bokeh.index.find_one(m); if (!v || !v.el || !v.el.isConnected) continue;"
        "  const r = v.el.getBoundingClientRect(); if (r.width > 0) right = Math.max(right, r.right); }"
        " return {scroll: document.documentElement.scrollWidth, window: window.innerWidth, right: right};")


def percolation_profile(path, p: float, Phi: float = 0.5, fill: float = 0.5, bins: int = 12, sigma: float = 0.01,
                        seed: int = 7, count: int = 400):
    """A synthetic measured profile of known truth, written to ``path`` as `drumseg measure` writes one.

    Each bin's value is the model's bed-area mean of phi_alpha over the bin (weight x, the bed's
    area element at half fill, MODEL.md section 4; 32-point Gauss-Legendre) for
    ``Mixture.percolation(p)``, plus Gaussian noise of standard deviation ``sigma`` (the stated
    error). Bins edged inside (0.05, 0.95). Returns the Dataset.
    """
    import numpy as np
    import xarray as xr

    import drumseg

    edges = np.linspace(0.05, 0.95, bins + 1)
    t, w = np.polynomial.legendre.leggauss(32)
    mean = np.empty(bins)
    mix = drumseg.Mixture.percolation(p)
    for k in range(bins):
        x = 0.5 * (edges[k + 1] - edges[k]) * t + 0.5 * (edges[k + 1] + edges[k])
        phi = drumseg.solve(mix, Phi, drum=drumseg.Drum(fill), x=x).phi_alpha
        mean[k] = np.sum(w * x * phi) / np.sum(w * x)
    noise = sigma * np.random.default_rng(seed).standard_normal(bins)
    # a measured fraction lies in [0, 1] (fit refuses anything else): noise on a pure bin is clipped
    ds = xr.Dataset({"phi_alpha": ("x", np.clip(mean + noise, 0.0, 1.0)), "phi_alpha_err": ("x", np.full(bins, sigma)),
                     "count": ("x", np.full(bins, count)), "x_lo": ("x", edges[:-1]), "x_hi": ("x", edges[1:])},
                    coords={"x": 0.5 * (edges[1:] + edges[:-1])},
                    attrs={"Phi": Phi, "fill": fill, "fraction": "number"})
    ds.to_netcdf(path)
    return ds
