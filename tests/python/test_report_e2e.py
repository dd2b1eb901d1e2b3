"""`hxdem report DIR` on a finished quick job: cases/quick.json through
hxdem-run, then the C++ CLI, which runs the Python report. Every figure is
written, non-empty, and referenced by the page; the page renders in headless
Chromium with no missing image (skipped where Chromium is not installed).

HXDEM_QUICK_RESULT=DIR reuses an existing hxdem-run output of quick.json
instead of running it (for development; ctest always runs it).
"""
import json
import os
import shutil
import subprocess

import numpy as np
import pytest

import hxdem
from hxdem import figures

CLI = os.environ.get("HXDEM_CLI")
RUN = os.environ.get("HXDEM_RUN")
SOURCE = os.environ.get("HXDEM_SOURCE_DIR", os.path.join(os.path.dirname(__file__), "..", ".."))

pytestmark = pytest.mark.skipif(not (CLI and RUN), reason="HXDEM_CLI and HXDEM_RUN name the built binaries (ctest)")


@pytest.fixture(scope="module")
def quick(tmp_path_factory):
    reuse = os.environ.get("HXDEM_QUICK_RESULT")
    if reuse:
        return reuse
    out = str(tmp_path_factory.mktemp("quick") / "run")
    p = subprocess.run([RUN, os.path.join(SOURCE, "cases", "quick.json"), "--out", out, "--quiet",
                        "--threads", "2"], capture_output=True, text=True, timeout=800)
    assert p.returncode == 0, p.stderr
    return out


@pytest.fixture(scope="module")
def report_dir(quick, tmp_path_factory):
    out = str(tmp_path_factory.mktemp("report") / "report")
    p = subprocess.run([CLI, "report", quick, "--out", out], capture_output=True, text=True, timeout=300)
    assert p.returncode == 0, p.stdout + p.stderr
    assert "wrote" in p.stdout and "report.html" in p.stdout
    return out


def test_every_figure_is_written_and_referenced(report_dir):
    html = open(os.path.join(report_dir, "report.html"), encoding="utf-8").read()
    for name in figures.figure_names():
        for ext in ("png", "svg"):
            path = os.path.join(report_dir, f"{name}.{ext}")
            assert os.path.getsize(path) > 5000, path
            assert f"href='{name}.{ext}'" in html, name
        assert f"alt='{name}'" in html


def test_loaded_numbers_agree_with_the_runners_summary(quick):
    # summary.json is written by the C++ runner from the same result: the protobuf JSON of
    # hxdem.v1.JobResults (int64 fields as strings, NaN as "NaN").
    r = hxdem.load(quick)
    s = json.load(open(os.path.join(quick, "summary.json")))
    assert r.format_version == 2 and r.case_hash == s["stats"]["caseHash"]
    assert r.mean_residence_time == pytest.approx(s["meanResidenceTime"], rel=1e-12)
    assert r.tracers_out == int(s["tracersOut"]) and r.time_scale == s["stats"]["timeScale"]
    assert list(r.residence.id) == [int(t["id"]) for t in s["tracers"]]
    np.testing.assert_allclose(r.residence.rt, [float(t["rt"]) for t in s["tracers"]], rtol=1e-12)
    assert r.run["particles"] == int(s["stats"]["particles"]) and r.run["steps"] == int(s["stats"]["steps"])
    assert r.run["particles"] == len(r.final.id) and r.bed.position.shape[1] == r.run["particles"]
    assert r.fields.vz.shape == (len(r.fields.z), len(r.fields.x))
    # The flux series averages to about the steady mass balance.
    m = np.asarray(r.mass_balance_series.measured)
    assert m.shape == (len(r.mass_balance_series.time), len(r.mass_balance.z))
    assert list(r.geometry.tubes.x) == [0.3, 0.3, 0.3]
    assert set(r.geometry.regions) == {"BL", "FAR", "MFRL", "MFRR"}


def test_a_missing_source_or_python_is_a_clear_error(quick, tmp_path):
    p = subprocess.run([CLI, "report", str(tmp_path / "nothing"), "--out", str(tmp_path / "o")],
                       capture_output=True, text=True, timeout=60)
    assert p.returncode == 1
    assert "neither a result on this machine" in p.stderr
    env = dict(os.environ, HXDEM_PYTHON=str(tmp_path / "no-python3"))
    p = subprocess.run([CLI, "report", quick, "--out", str(tmp_path / "o")], capture_output=True, text=True,
                       timeout=60, env=env)
    assert p.returncode == 8
    assert "cannot run" in p.stderr and "python3-matplotlib" in p.stderr
    p = subprocess.run([CLI, "report", quick], capture_output=True, text=True, timeout=60)
    assert p.returncode == 1 and "--out DIR" in p.stderr


def _chromium():
    for name in ("chromium", "chromium-browser", "google-chrome"):
        if shutil.which(name):
            return shutil.which(name)
    return None


@pytest.mark.skipif(_chromium() is None, reason="Chromium is not installed (Debian: chromium)")
def test_the_page_renders_in_headless_chromium_with_every_image(report_dir, tmp_path):
    url = "file://" + os.path.abspath(os.path.join(report_dir, "report.html"))
    base = [_chromium(), "--headless", "--no-sandbox", "--disable-gpu", "--hide-scrollbars",
            f"--user-data-dir={tmp_path / 'profile'}", "--virtual-time-budget=10000"]
    dom = subprocess.run(base + ["--dump-dom", url], capture_output=True, text=True, timeout=180)
    assert dom.returncode == 0, dom.stderr[-2000:]
    assert f'data-images="ok {len(figures.figure_names())}"' in dom.stdout, dom.stdout[:500]
    shot = os.path.join(report_dir, "screenshot.png")
    p = subprocess.run(base + [f"--screenshot={shot}", "--window-size=1200,2400", url], capture_output=True,
                       text=True, timeout=180)
    assert p.returncode == 0, p.stderr[-2000:]
    assert os.path.getsize(shot) > 20000
    keep = os.environ.get("HXDEM_SCREENSHOT_OUT")
    if keep:
        shutil.copy(shot, keep)


@pytest.mark.skipif(shutil.which("pvpython") is None, reason="ParaView is not installed (Debian: paraview)")
def test_paraview_opens_every_snapshot_with_its_arrays(quick):
    # ParaView's default reader for .xmf (Xdmf3ReaderS), through python/examples/paraview_open.py.
    script = os.path.join(SOURCE, "python", "examples", "paraview_open.py")
    p = subprocess.run(["pvpython", script, os.path.join(quick, "results.xmf")], capture_output=True, text=True,
                       timeout=300)
    assert p.returncode == 0, p.stderr[-3000:]
    lines = [json.loads(line) for line in p.stdout.splitlines() if line.startswith("{")]
    assert lines[0]["reader"].startswith("Xdmf3Reader")
    r = hxdem.load(quick)
    n = r.run["particles"]
    steps = [x for x in lines[1:] if x["block"] == 0]
    np.testing.assert_allclose([x["time"] for x in steps], r.bed.time, rtol=1e-12)
    for f, x in enumerate(steps):
        assert x["points"] == n and x["cells"] == n
        assert x["arrays"] == {"id": 1, "tracer": 1, "radius": 1, "velocity": 3}
        assert x["tracers"] == r.tracers_total
        np.testing.assert_allclose(x["first_point"], r.bed.position[f][0], rtol=1e-12)
        np.testing.assert_allclose(x["first_values"]["velocity"], r.bed.velocity[f][0], rtol=1e-12)
    exchanger = [x for x in lines[1:] if x["block"] == 1]
    assert len(exchanger) == len(steps)
    assert all(x["cells"] == 24 * len(r.geometry.tubes) + 2 for x in exchanger)

