"""The Snakemake HTML report of the CI experiment, opened in a real headless Chromium:
the claims table comes first, and every figure and table renders.

Skipped where Chromium or Playwright is missing (and Chromium cannot be installed: not
root or no apt-get), unless ``RLIAC_REQUIRE_BROWSER=1`` (set by ``.ci/run`` as root with
apt-get), where that is a failure."""

from __future__ import annotations

import os
import shutil
import subprocess

import pytest
from PIL import Image

from rliac.formats.result_tables import read_claims

from .conftest import REPO, run_snakemake

# No network here: keep Chromium from calling home (and failing, many times over).
CHROMIUM_ARGS = [
    "--no-sandbox",
    "--disable-gpu",
    "--disable-background-networking",
    "--disable-component-update",
    "--no-first-run",
]

FIGURES = {
    "fig4 (short corridor)": "figures/fig4_navigation_graph_short.png",
    "fig4 (long corridor)": "figures/fig4_navigation_graph_long.png",
    "fig6": "figures/fig6_error_per_room.png",
    "fig7": "figures/fig7_error_vs_time.png",
    "fig8": "figures/fig8_error_vs_frames.png",
    "fig9": "figures/fig9_motivations.png",
}


def _unavailable(reason: str) -> None:
    """Skip, or fail where the browser is required to run (``RLIAC_REQUIRE_BROWSER=1``)."""
    if os.environ.get("RLIAC_REQUIRE_BROWSER") == "1":
        pytest.fail(f"RLIAC_REQUIRE_BROWSER=1 but {reason}")
    pytest.skip(reason)


def _chromium() -> str:
    """Debian's Chromium; installed with apt-get when running as root without it."""
    path = shutil.which("chromium")
    if path is None and os.geteuid() == 0 and shutil.which("apt-get"):
        cmd = ["apt-get", "install", "-y", "--no-install-recommends", "chromium"]
        env = dict(os.environ, DEBIAN_FRONTEND="noninteractive")
        if subprocess.run(cmd, capture_output=True, env=env).returncode != 0:
            subprocess.run(["apt-get", "update"], capture_output=True, env=env)
            subprocess.run(cmd, capture_output=True, env=env)
        path = shutil.which("chromium")
    if path is None:
        _unavailable("Debian's chromium is not installed (and cannot be: not root or no apt-get)")
    return path


@pytest.fixture(scope="module")
def report(ci_data, tmp_path_factory):
    out = tmp_path_factory.mktemp("report") / "report.html"
    run_snakemake(
        ci_data,
        "--report",
        str(out),
        "--configfile",
        str(REPO / "config" / "ci.yaml"),
        check=True,
    )
    return out


@pytest.fixture(scope="module")
def page(report, tmp_path_factory):
    try:
        from playwright import sync_api
    except ImportError as exc:
        _unavailable(f"Playwright cannot be imported: {exc}")
    executable = _chromium()
    with sync_api.sync_playwright() as pw:
        context = pw.chromium.launch_persistent_context(
            str(tmp_path_factory.mktemp("chromium-profile")),
            executable_path=executable,
            headless=True,
            args=CHROMIUM_ARGS,
        )
        page = context.new_page()
        errors: list[str] = []
        page.on("pageerror", lambda exc: errors.append(str(exc)))
        page.goto(report.as_uri())
        page.get_by_text("Results", exact=True).first.wait_for(timeout=30_000)
        yield page
        context.close()
        assert errors == [], f"JavaScript errors in the report: {errors}"


def _open_category(page, category: str) -> None:
    """Show the results of ``category`` in the navigation panel, from wherever it is."""
    if not page.get_by_text(category, exact=True).first.is_visible():
        page.get_by_text("Results", exact=True).first.click()  # the breadcrumb
    page.get_by_text(category, exact=True).first.click()


def _view(page, label: str) -> None:
    """Click the view (eye) button of the result labelled ``label``."""
    row = page.locator(f"xpath=//*[normalize-space(text())='{label}']/ancestor::*[.//a][1]")
    row.locator("a").first.click()


def test_report_lists_the_claims_first(page):
    text = page.inner_text("body")
    cats = [c for c in ("1. Claims", "2. Summary", "3. Figures", "4. Configuration") if c in text]
    assert cats == ["1. Claims", "2. Summary", "3. Figures", "4. Configuration"], text
    assert text.index("1. Claims") < text.index("3. Figures")


@pytest.mark.parametrize("label", list(FIGURES))
def test_every_figure_renders(page, ci_data, label):
    _open_category(page, "3. Figures")
    _view(page, label)
    png = ci_data / "results/ci" / FIGURES[label]
    with Image.open(png) as im:
        width, height = im.size
    img = page.locator("img[src^='data:image/png']")
    img.wait_for(timeout=10_000)
    size = img.evaluate("x => [x.complete, x.naturalWidth, x.naturalHeight]")
    assert size == [True, width, height], f"{label}: {size} vs the PNG's {width}x{height}"


def test_claims_table_renders_every_claim(page, ci_data):
    _open_category(page, "1. Claims")
    _view(page, "claims")
    frame = page.frame_locator("iframe")
    rows = frame.locator("tbody tr")
    rows.first.wait_for(timeout=10_000)
    claims = read_claims(ci_data / "results/ci/tables/claims.tsv")
    assert rows.count() == len(claims)
    shown = frame.locator("tbody tr td:first-child").all_inner_texts()
    assert shown == list(claims["id"])
    verdicts = set(
        frame.locator("td.holds, td.inconclusive, td.contradicted, td.not-tested").all_inner_texts()
    )
    assert verdicts == set(claims["verdict"])


def test_qc_warnings_table_renders_every_row(page, ci_data):
    from rliac.qc import read_warnings

    _open_category(page, "5. Quality control")
    _view(page, "warnings")
    frame = page.frame_locator("iframe")
    rows = frame.locator("tbody tr")
    rows.first.wait_for(timeout=10_000)
    table = read_warnings(ci_data / "results/ci/qc/warnings.tsv")
    assert rows.count() == len(table)
    assert frame.locator("tbody tr td:nth-child(2)").all_inner_texts() == list(table["kind"])
    total = int(table["count"].sum())
    intro = frame.locator("p.intro").first.inner_text()
    assert intro == "No warnings." if total == 0 else intro.startswith(f"{total} warning(s)")


def test_a_missing_browser_fails_where_it_is_required(monkeypatch):
    monkeypatch.delenv("RLIAC_REQUIRE_BROWSER", raising=False)
    with pytest.raises(pytest.skip.Exception, match="no browser here"):
        _unavailable("no browser here")
    monkeypatch.setenv("RLIAC_REQUIRE_BROWSER", "1")
    with pytest.raises(pytest.fail.Exception, match="RLIAC_REQUIRE_BROWSER=1 but no browser"):
        _unavailable("no browser here")
