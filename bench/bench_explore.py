"""How fast does ``drumseg explore`` follow a slider? (and the docs' screenshots)

Two numbers, medians over ``--moves`` slider steps:

- server: ``Explorer.update()`` in this process (evaluate the point: one solve for the
  profiles, one for the rings, the printed curves; new data for every view);
- browser: in headless chromium against ``drumseg explore`` on 127.0.0.1, from the keydown on
  the slider's handle (a keyboard step, as a user's arrow key) to the page showing the new
  metrics, plus two animation frames (the frame that paints them). The server sends every
  change of one move in one message (``pn.io.hold``), so that frame also paints the drum's
  new colours and the profiles.

    python3 bench/bench_explore.py [--moves 20] [--screenshots docs/img]

Prints the medians and quartiles; with ``--screenshots DIR`` also writes DIR/explore.png (the
point tab), DIR/explore_map.png (the map tab) and DIR/explore_time.png (the time tab) at 1280
pixels wide, and DIR/explore_1280.png, DIR/explore_1920.png (the point tab after a fit of
p = 14.27, beyond the p slider's usual range).
"""

from __future__ import annotations

import argparse
import pathlib
import statistics
import tempfile
import time

from drumseg.explorer import testing as web

#: JS: after the next keydown on arguments[0], wait for the metrics pane to change, then two
#: animation frames; leave the milliseconds since the keydown in window.__step_ms.
_TIME_ONE_STEP = """
window.__step_ms = null;
const handle = arguments[0], done = (v) => { window.__step_ms = v; };
const host = window.deep(document, '.metrics');
let t0 = null;
handle.addEventListener('keydown', () => { t0 = performance.now(); }, {capture: true, once: true});
const obs = new MutationObserver(() => {
  if (t0 === null) return;
  obs.disconnect();
  requestAnimationFrame(() => requestAnimationFrame(() => done(performance.now() - t0)));
});
obs.observe(host.shadowRoot || host, {subtree: true, childList: true, characterData: true});
"""


#: JS: as _TIME_ONE_STEP, but also when the drum's bed data is applied in the browser
#: (window.__t.bed) and the frame after it (window.__t.paint), from the keydown.
_TIME_PARTS = """
window.__t = {};
const handle = arguments[0];
handle.addEventListener('keydown', () => { window.__t.key = performance.now(); }, {capture: true, once: true});
const src = Bokeh.documents[0].get_model_by_name('drum_figure').renderers[0].data_source;
const applied = () => { if (window.__t.bed || !window.__t.key) return; window.__t.bed = performance.now();
  requestAnimationFrame(() => requestAnimationFrame(() => { window.__t.paint = performance.now(); })); };
src.patching.connect(applied); src.change.connect(applied);
"""


def _quartiles(v):
    q = statistics.quantiles(v, n=4)
    return f"median {statistics.median(v):.1f} ms (quartiles {q[0]:.1f}, {q[2]:.1f}; n = {len(v)})"


def server_side(moves: int) -> list:
    from drumseg.explorer.app import Explorer

    e = Explorer("surface")
    out = []
    for k in range(moves):
        e.sliders["s"].value = 10.0 + 0.1 * (k + 1)
        out.append(e.last_update_ms)
    return out


def browser_side(moves: int, screenshots=None) -> list:
    from selenium.webdriver.common.keys import Keys

    out = []
    with web.server() as url:
        driver = web.chromium(1500, 950)
        try:
            web.open_page(driver, url)
            handle = web.slider_handle(driver, "s")
            for _ in range(moves):
                driver.execute_script(_TIME_ONE_STEP, handle)   # arm the observer, then press the key
                handle.send_keys(Keys.ARROW_RIGHT)
                out.append(float(web.wait_for(driver, "return window.__step_ms", 20)))
                time.sleep(0.2)
            parts = []
            for _ in range(moves):
                driver.execute_script(_TIME_PARTS, handle)
                handle.send_keys(Keys.ARROW_RIGHT)
                t = web.wait_for(driver, "return window.__t.paint && window.__t", 20)
                parts.append((t["bed"] - t["key"], t["paint"] - t["bed"]))
                time.sleep(0.2)
            print("browser keydown -> drum data applied:", _quartiles([p[0] for p in parts]))
            print("browser drum data applied -> next paint:", _quartiles([p[1] for p in parts]))
            if screenshots is not None:
                _screenshots(driver, pathlib.Path(screenshots))
        finally:
            driver.quit()
    return out


def _screenshots(driver, folder: pathlib.Path) -> None:
    """docs/img: the point tab, the map and the time tab of a percolation mixture in a drum filled
    to 70 % (at 1280 pixels wide), and the point tab after a fit beyond the p slider's usual range
    at 1280 and 1920 pixels wide (the layout must fit both)."""
    folder.mkdir(parents=True, exist_ok=True)
    driver.set_window_size(1280, 950)
    _percolation_point(driver, folder)
    _time_tab(driver, folder / "explore_time.png")
    for width in (1280, 1920):
        driver.set_window_size(width, 950)
        _fitted_point(driver, folder / f"explore_{width}.png", width == 1280)


def _percolation_point(driver, folder: pathlib.Path) -> None:
    web.set_model_value(driver, "scene", "percolation")
    web.wait_for(driver, "return !!window.deep(document, '.slider-p')", 20)
    web.set_model_value(driver, "Phi", 0.4)
    web.set_model_value(driver, "fill", 0.7)
    time.sleep(3)
    driver.save_screenshot(str(folder / "explore.png"))
    web.select_tab(driver, "Map")
    web.set_model_value(driver, "points per axis", 25)
    web.click_checkbox(driver, "around the current point (half of each range)")   # off: whole ranges
    web.start_map(driver)   # clicked again while a click is lost (the button not wired yet)
    web.wait_for(driver, "const e = window.deep(document, '#map-text'); return e && e.textContent.includes('done');",
                 180)
    time.sleep(2)
    driver.save_screenshot(str(folder / "explore_map.png"))


def _time_tab(driver, path: pathlib.Path) -> None:
    """The Time tab at the same point: 2 revolutions from the mixed start, the drum at 0.25."""
    web.select_tab(driver, "Time")
    web.wait_for(driver, "const e = window.deep(document, '#time-text'); return e && e.textContent.includes('t63');",
                 60)
    web.set_model_value(driver, "revolutions", 2)
    web.wait_for(driver, "const e = window.deep(document, '#time-text'); return e && e.textContent.includes("
                 "'after 2 revolutions');", 60)
    web.set_model_value(driver, "drum at revolution", 0.25)
    time.sleep(3)
    driver.save_screenshot(str(path))


def _fitted_point(driver, path: pathlib.Path, fit: bool) -> None:
    """A synthetic profile of p = 14.27 fitted from the percolation scene's start (p = 2)."""
    if fit:
        web.set_model_value(driver, "scene", "size")
        web.set_model_value(driver, "scene", "percolation")   # the scene's start values
        web.select_tab(driver, "Measured profile & fit")
        with tempfile.TemporaryDirectory() as tmp:
            web.percolation_profile(pathlib.Path(tmp) / "profile_p14.nc", 14.27)
            web.element(driver, "input[type=file]").send_keys(str(pathlib.Path(tmp) / "profile_p14.nc"))
            web.wait_for(driver, "const e = window.deep(document, '#profile-text'); return e &&"
                         " e.textContent.includes('bins');", 30)
        web.click_button(driver, "Fit")
        web.wait_for(driver, "const e = window.deep(document, '#fit-text'); return e && e.textContent.includes("
                     "'chi2');", 60)
    web.select_tab(driver, "Point")
    time.sleep(3)
    driver.save_screenshot(str(path))


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--moves", type=int, default=20)
    ap.add_argument("--screenshots", type=pathlib.Path, default=None)
    args = ap.parse_args()
    print("server  Explorer.update():", _quartiles(server_side(args.moves)))
    print("browser keydown -> new metrics painted:", _quartiles(browser_side(args.moves, args.screenshots)))


if __name__ == "__main__":
    main()
