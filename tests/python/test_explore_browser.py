"""``drumseg explore`` in a real browser: Debian's chromium, headless, driven by selenium.

One server (``python -m drumseg explore`` on a free port of 127.0.0.1, stopped at the end) and
one browser for the module, on one page; each test that needs the start values of a scene
switches to it (a scene switch resets every slider). The numbers on the page
are compared with ``drumseg.solve`` computed here at the slider values read from the page; the
fit with the known truth of a synthetic profile. Chromium reaches nothing but 127.0.0.1.
Missing selenium or chromium fails these tests (it never skips them): install with the README's
test command (``make test`` installs the Debian packages chromium and chromium-driver).
"""

from __future__ import annotations

import math
import os

import numpy as np
import pytest

import drumseg

try:
    from selenium.webdriver.common.actions.action_builder import ActionBuilder
    from selenium.webdriver.common.keys import Keys
except ImportError:  # fail, not skip: the browser tests are part of the suite
    ActionBuilder = Keys = None

from drumseg.explorer import state, testing as web

@pytest.fixture(scope="module")
def page():
    """The page, loaded once for the module (each test starts its scene afresh: :func:`_start`)."""
    if Keys is None:
        pytest.fail("selenium is not installed: pip install 'drumseg[test]'")
    for exe in (web.CHROMIUM, web.CHROMEDRIVER):
        if not os.access(exe, os.X_OK):
            pytest.fail(f"{exe} is missing: apt-get install chromium chromium-driver (the Makefile's DEBS)")
    with web.server(while_starting=web.chromium) as (url, driver):   # the browser starts beside the server
        try:
            web.open_page(driver, url)
            yield driver
        finally:
            driver.quit()


def _show_scene(page, scene):
    web.set_model_value(page, "scene", scene)
    first = state.scene_params(scene)[0]
    web.wait_for(page, "return !!window.deep(document, '.slider-' + arguments[0])", 15, first)


def _start(page, scene):
    """Show ``scene`` at its start values (choosing a scene resets every slider)."""
    if web.model_value(page, "scene") == scene:
        _show_scene(page, "percolation" if scene != "percolation" else "size")
    _show_scene(page, scene)


def _metrics_on_page(driver):
    return web.metrics(driver)


def _shows(page, sol, timeout=20.0):
    """Wait until the page shows the metrics of ``sol``; then they must be equal."""
    want = _expected(sol)
    try:
        web.until(lambda: _metrics_on_page(page) == want, timeout, "the page's metrics")
    except TimeoutError:
        pass
    assert _metrics_on_page(page) == want


def _expected(sol):
    return {k: repr(float(getattr(sol, k))) if not math.isnan(getattr(sol, k)) else "nan"
            for k in ("index", "lacey", "phi_core", "phi_wall", "u0", "asymmetry")}


def test_slider_moves_the_numbers_and_the_picture(page):
    _start(page, "surface")
    before_png = web.figure_png(page, "drum_figure")
    before = web.text(page, "#metric-index")
    handle = web.slider_handle(page, "s")
    for _ in range(3):  # three steps of 0.1 to the right, from s = 10, by keyboard on the slider's handle
        handle.send_keys(Keys.ARROW_RIGHT)
    s = web.until(lambda: abs(web.model_value(page, "s") - 10.3) < 1e-9 and web.model_value(page, "s"), 15,
                  "the slider at s = 10.3")
    Phi, fill = web.model_value(page, "Phi"), web.model_value(page, "fill")
    sol = drumseg.solve(drumseg.Mixture.surface(s), Phi, drum=drumseg.Drum(fill))
    assert _expected(sol)["index"] != before
    _shows(page, sol)
    assert web.text(page, "#status-text") == f"method {sol.method}, status {sol.status} (success): {sol.message}"
    # the picture changed: the drum's canvas is redrawn with the new rings
    after_png = web.wait_for(page, "const m = Bokeh.documents[0].get_model_by_name('drum_figure');"
                             " const u = Bokeh.index.find_one(m).canvas_view.compose().canvas.toDataURL();"
                             " return u !== arguments[0] && u;", 10, before_png)
    assert after_png != before_png
    # and a second slider, moved through the widget's model (as a drag would end), Phi = 0.3
    web.set_model_value(page, "Phi", 0.3)
    _shows(page, drumseg.solve(drumseg.Mixture.surface(s), 0.3, drum=drumseg.Drum(fill)))


def test_bad_combination_shows_the_reason(page):
    _start(page, "size")
    for name, value in (("theta", 0.5), ("gamma_c", 0.1), ("fill", 0.15)):   # very smooth grains, kiln-like fill
        web.set_model_value(page, name, value)
    sol = drumseg.solve(drumseg.Mixture.size(0.5, gamma_c=0.1), 0.5, drum=drumseg.Drum(0.15))
    assert sol.status != 0 and "out of [0, 1]" in sol.message   # a model limit: u_alpha driven out of [0, 1]
    want = f"method {sol.method}, status {sol.status} ({'success' if sol.success else 'failed'}): {sol.message}"
    try:
        web.until(lambda: web.text(page, "#status-text") == want, 20, "the status")
    except TimeoutError:
        pass
    assert web.text(page, "#status-text") == want
    _shows(page, sol)   # the NaN metrics shown as nan, not blank
    assert "outside the validity band" in web.text(page, "#band-text")


def test_map_in_the_background_and_click_to_move(page):
    _start(page, "surface")
    web.select_tab(page, "Map")
    web.set_model_value(page, "points per axis", 10)
    web.start_map(page)   # clicked again while a click is lost (the button not wired yet)
    web.wait_for(page, "const e = window.deep(document, '#map-text'); return e && e.textContent.includes('done');",
                 30)
    # the map's cells are the index of solve() at the grid around the point s = 10, Phi = 0.5: half of
    # each slider's range (s in [0.1, 50], Phi in [0.01, 0.99]) centred there, shifted into the range
    img = np.array(web.source_data(page, "map_figure", 0, "image")[0], float).reshape(10, 10)
    s_axis, Phi_axis = np.linspace(0.1, 0.1 + 24.95, 10), np.linspace(0.255, 0.745, 10)
    shown = {k: web.model_value(page, k) for k in ("s", "gamma_a", "gamma_c", "a", "Phi", "fill")}
    assert {k: shown[k] for k in ("gamma_a", "gamma_c", "a", "fill")} == {"gamma_a": 1, "gamma_c": 1, "a": 1,
                                                                          "fill": 0.5}, shown
    for i, j in ((0, 0), (3, 7), (9, 2)):
        ref = drumseg.solve(drumseg.Mixture.surface(s_axis[j]), Phi_axis[i]).index
        assert img[i, j] == pytest.approx(ref, rel=1e-12, abs=1e-15), (i, j, shown, web.text(page, "#map-text"))
    # click on the cell (i, j) = (6, 4): the sliders move there and the numbers follow
    left, top, width, height, x0, x1, y0, y1 = web.figure_frame(page, "map_figure")
    px = left + (s_axis[4] - x0) / (x1 - x0) * width
    py = top + (y1 - Phi_axis[6]) / (y1 - y0) * height
    actions = ActionBuilder(page)
    actions.pointer_action.move_to_location(int(round(px)), int(round(py)))
    actions.pointer_action.click()
    actions.perform()
    cell_s, cell_Phi = (x1 - x0) / width, (y1 - y0) / height   # data units per pixel
    try:
        web.until(lambda: abs(web.model_value(page, "s") - s_axis[4]) < 2 * cell_s, 20, "the sliders to move")
    except TimeoutError:
        pass
    s, Phi = web.model_value(page, "s"), web.model_value(page, "Phi")
    assert s == pytest.approx(s_axis[4], abs=2 * cell_s) and Phi == pytest.approx(Phi_axis[6], abs=2 * cell_Phi)
    _shows(page, drumseg.solve(drumseg.Mixture.surface(s), Phi))
    marker = web.source_data(page, "map_figure", 1, "x")
    assert marker == [s]


def test_time_tab_index_and_drum_at_a_revolution(page):
    """The Time tab: the index curve is drumseg.evolve's at the sliders' point, and the drum slider
    (moved by keyboard) shows evolve's revolution, index and bed there."""
    _start(page, "surface")
    web.set_model_value(page, "fill", 0.3)           # below half fill: a rise over more than half a turn
    web.until(lambda: web.model_value(page, "fill") == 0.3, 30, "fill = 0.3")
    web.select_tab(page, "Time")
    try:
        web.wait_for(page, "const e = window.deep(document, '#time-text');"
                     " return e && e.textContent.includes('t63');", 60)
        point = state.Point("surface", {k: web.model_value(page, k) for k in state.scene_params("surface")},
                            web.model_value(page, "Phi"), web.model_value(page, "fill"))
        revolutions = web.model_value(page, "revolutions")
        ref = drumseg.evolve(point.mixture(), point.Phi, drum=drumseg.Drum(point.fill), revolutions=revolutions,
                             n_out=int(round(20 * revolutions)) + 1)   # 20 outputs per revolution (docs)
        web.until(lambda: len(web.source_data(page, "time_figure", 0, "index")) == ref.sizes["revolution"], 60,
                  "the index curve")
        np.testing.assert_array_equal(web.source_data(page, "time_figure", 0, "index"), ref["index"].values)
        assert f"t63 = {float(ref.t63):.4g}" in web.text(page, "#time-text")
        frame = lambda: web.text(page, "#time-frame") or ""   # noqa: E731
        web.set_model_value(page, "drum at revolution", 0.1)
        web.until(lambda: frame().startswith("revolution 0.1"), 60, "the drum at 0.1 revolution")
        handle = web.slider_handle(page, "time")
        for _ in range(2):                             # two keyboard steps of 0.05 revolution
            handle.send_keys(Keys.ARROW_RIGHT)
        row = int(np.argmin(np.abs(ref["revolution"].values - 0.2)))
        want = f"revolution {float(ref.revolution[row])!r}: index {float(ref['index'][row])!r}"
        try:
            web.until(lambda: frame() == want, 60, "the drum at 0.2 revolution")
        except TimeoutError:
            pass
        assert frame() == want
        assert web.model_value(page, "drum at revolution") == pytest.approx(0.2, abs=1e-12)
        # the rings, drawn outermost first, are evolve's bed cells at that revolution
        sec = state.evaluate(point).section
        cells = np.searchsorted(ref["x_edge"].values, 0.5 * (sec.x_edges[1:] + sec.x_edges[:-1]), side="right") - 1
        np.testing.assert_array_equal(web.source_data(page, "time_drum_figure", 0, "value"),
                                      ref["phi_alpha"].values[row][cells][::-1])
    finally:
        web.select_tab(page, "Point")


# ------------------------------------------------------------ measured profile and fit
#: The truth of the synthetic profile: p beyond the p slider's usual range [-10, 10], so the fit
#: must widen the slider (a clipped slider would show p = 10 beside the metrics of p = 14.27).
P_TRUE, SIGMA = 14.27, 0.01


def _synthetic_profile(path, p=P_TRUE):
    """The model's bin means plus noise of a known sigma (:func:`drumseg.explorer.testing.percolation_profile`)."""
    return web.percolation_profile(path, p, sigma=SIGMA)


def _upload(page, path):
    """Choose the file ``path`` (a name no earlier upload had) in the page; the page's line about it."""
    web.element(page, "input[type=file]").send_keys(str(path))
    return web.wait_for(page, "const e = window.deep(document, '#profile-text');"
                        " return e && e.textContent.includes(arguments[0]) && e.textContent;", 20, path.name)


def _sliders_on_page(page, scene):
    return {k: web.model_value(page, k) for k in state.scene_params(scene) + ("Phi", "fill")}


def test_fit_moves_sliders_and_metrics_to_the_same_point(page, tmp_path):
    ds = _synthetic_profile(tmp_path / "profile.nc")
    _start(page, "percolation")
    web.select_tab(page, "Measured profile & fit")
    web.wait_for(page, "return !!window.deep(document, 'input[type=file]')", 15)
    assert "12 bins" in _upload(page, tmp_path / "profile.nc")
    # overlaid on the phi profile: the file's points (renderers: band, model, printed, first order, whiskers, points)
    web.until(lambda: len(web.source_data(page, "phi_alpha_figure", 5, "x")) == ds.sizes["x"], 15, "the overlay")
    np.testing.assert_array_equal(web.source_data(page, "phi_alpha_figure", 5, "phi_alpha"), ds["phi_alpha"].values)
    web.click_button(page, "Fit")
    text = web.wait_for(page, "const e = window.deep(document, '#fit-text'); return e && e.textContent.includes("
                        "'chi2') && e.textContent;", 60)
    assert "success" in text, text
    line = [ln for ln in text.splitlines() if ln.startswith("p = ")][0]
    value, error = (float(v) for v in line[4:].split(" ± "))
    assert abs(value - P_TRUE) < 4 * error and 0 < error < 1    # the known truth, an honest error
    # the p slider holds the fitted value (not clipped to 10): its range widened, and the page says so
    p = web.until(lambda: abs(web.model_value(page, "p") - value) < 1e-5 * value and web.model_value(page, "p"),
                  15, "the p slider at the fitted value")
    start, end = web.slider_range(page, "p")
    assert start <= p <= end and end > 10
    assert web.slider_text(page, "p") == f"p: {p:.2f}"
    assert "p = " in web.text(page, "#range-note") and "[-10, 10]" in web.text(page, "#range-note")
    # the metrics are those of the point the sliders show (read back from the page)
    shown = _sliders_on_page(page, "percolation")
    assert (shown["Phi"], shown["fill"]) == (0.5, 0.5)
    mixture = drumseg.Mixture.percolation(shown["p"], gamma_a=shown["gamma_a"], gamma_c=shown["gamma_c"],
                                          a=shown["a"])
    _shows(page, drumseg.solve(mixture, shown["Phi"], drum=drumseg.Drum(shown["fill"])))


def test_bad_uploads_say_why_on_the_page(page, tmp_path):
    if web.model_value(page, "scene") != "percolation":   # any point will do: no reset needed
        _show_scene(page, "percolation")
    web.select_tab(page, "Measured profile & fit")
    web.wait_for(page, "return !!window.deep(document, 'input[type=file]')", 15)
    ds = _synthetic_profile(tmp_path / "good.nc", p=2.0)
    ds.attrs["Phi"] = "about a half"                                  # a text Phi attribute
    ds.to_netcdf(tmp_path / "text_phi.nc")
    msg = _upload(page, tmp_path / "text_phi.nc")
    assert "text_phi.nc" in msg and "about a half" in msg and "(0, 1)" in msg, msg
    big = tmp_path / "big.nc"                                         # 40 MB: over the limit
    with open(big, "wb") as f:
        f.truncate(40 * 2 ** 20)
    msg = _upload(page, big)
    assert "40.0 MB" in msg and "at most 16 MB" in msg, msg
    # refused in the browser: the FileInput never took the 40 MB (it holds at most the small file before)
    held = page.execute_script("for (const m of Bokeh.documents[0]._all_models.values())"
                               " if (m.type && m.type.endsWith('FileInput'))"
                               "  return m.properties.value.is_unset ? 0 : m.value.length;")
    assert held < 2 ** 20, held
    # the page is alive (the connection was not dropped): a good file still loads
    assert "12 bins" in _upload(page, tmp_path / "good.nc")


@pytest.mark.parametrize("width", [1280, 1920])
def test_layout_fits_the_window(page, width):
    """No figure reaches beyond the window, on any tab (at 1400 pixels the profiles were cut off)."""
    page.set_window_size(width, 1000)
    try:
        for tab in ("Point", "Time", "Map", "Measured profile & fit"):
            web.select_tab(page, tab)
            web.until(lambda: web.overflow(page)["right"] > 0, 10, f"the figures of tab {tab!r}")
            o = web.overflow(page)
            assert o["right"] <= o["window"] and o["scroll"] <= o["window"], (tab, o)
    finally:
        web.select_tab(page, "Point")
        page.set_window_size(1400, 1000)
