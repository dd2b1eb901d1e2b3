"""The validation scripts read what hxdem-run writes: validation/sensitivity_table.py
and validation/liggghts/compare.py on the summary.json (JobResults JSON) of a
tiny case run here, so a change of the results layout cannot silently break
them. compare.py's LIGGGHTS side is a synthetic analysis (the JSON analyse.py
writes), its deck's study.json the one make_deck.py makes from the same case.
The tiny case (0.3 m slab, one tube, K = 1500) runs in a few seconds."""
import json
import math
import os
import shutil
import subprocess
import sys

import pytest

RUN = os.environ.get("HXDEM_RUN")
SOURCE = os.environ.get("HXDEM_SOURCE_DIR", os.path.join(os.path.dirname(__file__), "..", ".."))
TABLE = os.path.join(SOURCE, "validation", "sensitivity_table.py")
COMPARE = os.path.join(SOURCE, "validation", "liggghts", "compare.py")
MAKE_DECK = os.path.join(SOURCE, "validation", "liggghts", "make_deck.py")

pytestmark = pytest.mark.skipif(not RUN, reason="HXDEM_RUN names the built hxdem-run (ctest sets it)")

TINY = {"name": "tiny", "particles": {"diameter": 0.04},
        "exchanger": {"width": 0.3, "height": 0.2, "depth": 0.1, "periodicDepth": True, "fillHeight": 0.45},
        "tubes": [{"x": 0.15, "z": 0.1, "diameter": 0.06}], "timeScale": 1500,
        "numerics": {"threads": 1}, "settle": {"maxTime": 5, "kePerParticle": 1e-6}, "stop": {"maxPhysicalTime": 2000}}


@pytest.fixture(scope="module")
def run_dir(tmp_path_factory):
    # The layout validation/sensitivity.sh makes: DIR/case.json, then hxdem-run --out DIR.
    d = tmp_path_factory.mktemp("sens") / "tiny-s1"
    d.mkdir()
    (d / "case.json").write_text(json.dumps(TINY))
    p = subprocess.run([RUN, str(d / "case.json"), "--out", str(d), "--quiet"], capture_output=True, text=True,
                       timeout=300)
    assert p.returncode == 0, p.stderr
    return d


@pytest.fixture(scope="module")
def summary(run_dir):
    return json.loads((run_dir / "summary.json").read_text())


def script(*args, check=True):
    p = subprocess.run([sys.executable, *map(str, args)], capture_output=True, text=True, timeout=120,
                       env=dict(os.environ, HXDEM_RUN=RUN))
    if check:
        assert p.returncode == 0, p.stdout + p.stderr
    return p


def table_rows(text):
    """A markdown table -> {first cell: [other cells]} (the header and rule lines skipped)."""
    rows = {}
    lines = [l for l in text.splitlines() if l.startswith("|")]
    for line in lines[2:]:
        cells = [c.strip() for c in line.strip("|").split("|")]
        rows[cells[0]] = cells[1:]
    return rows


def test_sensitivity_table_reads_the_results_json(run_dir, summary):
    out = script(TABLE, run_dir, run_dir, "--mean", f"two={run_dir},{run_dir}").stdout
    rows = table_rows(out)
    st = summary["stats"]
    assert rows["particles"][:3] == [st["particles"]] * 3  # int64: a JSON string
    assert rows["settle steps"][0] == st["settleSteps"]
    assert rows["mean residence time [s]"][0] == f"{summary['meanResidenceTime']:.0f}"
    left = int(summary["tracersTotal"]) - int(summary["tracersOut"])
    assert rows["tracers left at the stop"][0] == str(left)
    for b in summary["rtProfile"]:
        assert rows[f"RT {b['label']}"][0] == f"{b['mean']:.3f} ({b['count']})"
    for v in summary["voidages"]:
        assert rows[f"voidage {v['name']} [%]"][0] == f"{100 * v['voidage']:.1f} ± {100 * v['stdError']:.1f}"
    for r in summary["regions"]:
        # Every region number with its batch-means error (the tiny run has enough batches).
        assert math.isfinite(float(r["vzStdError"])), r
        assert rows[f"v_z {r['name']} [1e-4 m/s]"][0] == f"{1e4 * r['vz']:.2f} ± {1e4 * float(r['vzStdError']):.2f}"
        assert rows[f"v_x {r['name']} [1e-4 m/s]"][0] == (f"{1e4 * r.get('vx', 0.0):.2f} ± "
                                                         f"{1e4 * float(r['vxStdError']):.2f}")
        assert rows[f"solid fraction {r['name']}"][0] == (f"{r['solidFraction']:.3f} ± "
                                                          f"{float(r['solidFractionStdError']):.3f}")
        # The mean column of two identical runs: the value alone, its s.d. zero.
        assert rows[f"v_z {r['name']} [1e-4 m/s]"][2] == f"{1e4 * r['vz']:.2f}"
    rts = [float(t["rt"]) for t in summary["tracers"] if math.isfinite(float(t["rt"]))]
    assert rows["RT max"][0] == f"{max(rts):.3f}"
    # The solid fraction above the baffle: expected flux / (v_b W D), with the geometry of
    # the case.json beside summary.json (width 0.3 m, depth 0.1 m, the default baffle speed).
    resolved = json.loads(subprocess.run([RUN, str(run_dir / "case.json"), "--resolved-config"],
                                         capture_output=True, text=True, check=True).stdout)["geometry"]
    assert (resolved["width"], resolved["depth"]) == (0.3, 0.1)
    phi = summary["massBalance"][0]["expected"] / (resolved["baffle_speed"] * 0.3 * 0.1)
    assert 0.3 < phi < 0.7  # a settled random bed
    assert rows["solid fraction above the baffle"][0] == f"{phi:.3f}"
    # Two identical runs: the mean is the run's value, the standard deviation zero.
    assert rows["particles"][2] == st["particles"] and float(rows["particles"][3]) == 0.0


def test_sensitivity_table_without_the_case_shows_no_solid_fraction(run_dir, summary, tmp_path):
    bare = tmp_path / "bare"
    bare.mkdir()
    shutil.copy(run_dir / "summary.json", bare / "summary.json")
    rows = table_rows(script(TABLE, bare).stdout)
    assert rows["solid fraction above the baffle"] == ["—"]
    assert rows["particles"] == [summary["stats"]["particles"]]


def test_the_old_summary_layout_is_a_clear_error(tmp_path):
    (tmp_path / "summary.json").write_text(json.dumps({"format": "hxdem-summary", "config": {}, "run": {}}))
    p = script(TABLE, tmp_path, check=False)
    assert p.returncode != 0
    assert "not the JobResults JSON" in p.stderr and "rerun the case" in p.stderr


@pytest.fixture(scope="module")
def deck(run_dir, tmp_path_factory):
    pytest.importorskip("numpy", reason="compare.py and make_deck.py need numpy (Debian: python3-numpy)")
    d = tmp_path_factory.mktemp("deck") / "liggghts"
    script(MAKE_DECK, run_dir / "case.json", d, "--hxdem-run", RUN)
    return d


def synthetic_analysis(study):
    """What analyse.py writes, with made-up LIGGGHTS numbers (NaN as null, as analyse.to_json)."""
    an = study["analysis"]
    return {"code": "LIGGGHTS 3.8.0", "window": [100.0, 900.0], "samples": 41, "particles": 240,
            "tracers": {"total": 21, "out": 20, "not_out": 1, "mean_residence_time": 512.5},
            "rt_profile": [{"label": f"bin {k + 1}", "count": 7, "censored": k % 2, "mean": 1.0 + 0.1 * k,
                            "ci_lo": None if k == 0 else 0.9, "ci_hi": None if k == 0 else 1.3}
                           for k in range(3)],
            "window_note": "averaging window shortened to [100.0, 900.0] s: the discharge ended at 900.0 s",
            "error_batches": 4,
            "regions": [{"name": r["name"], "vz": -3.0e-4, "vz_err": 1.0e-5, "vx": 0.5e-4, "vx_err": 0.2e-4}
                        for r in an["regions"]],
            "voidages": [{"name": v["name"], "voidage": 0.5, "err": 0.01} for v in an["voidage_areas"]],
            "mass_balance": [{"z": z, "relative_error": 0.02} for z in an["flux_planes_z"]],
            "baffle_layer_solid_fraction": 0.55}


def test_compare_puts_the_results_json_beside_liggghts(run_dir, summary, deck, tmp_path):
    study = json.loads((deck / "study.json").read_text())
    analysis = tmp_path / "analysis.json"
    analysis.write_text(json.dumps(synthetic_analysis(study)))
    out = script(COMPARE, run_dir, deck, "--analysis", analysis).stdout
    assert out.startswith("K = 1500; LIGGGHTS window 100-900 s physical, 41 samples")
    # hxdem's window as it reports it, and the errors' batch rule of both codes.
    w = summary["averagingWindow"]
    assert f"hxdem: {w['note']} ({w['samples']} samples)" in out
    assert "LIGGGHTS: averaging window shortened to [100.0, 900.0] s" in out
    nb = w.get("errorBatches", 0)
    assert ("hxdem " + (f"{nb} batches" if nb >= 2 else "too few samples for 2 batches") + "; LIGGGHTS 4 batches") in out
    rows = table_rows(out)
    assert rows["particles"] == [summary["stats"]["particles"], "240"]
    assert rows["tracers out / total"] == [f"{summary['tracersOut']} / {summary['tracersTotal']}", "20 / 21"]
    # compare.py recomputes hxdem's mean from the tracers' times: every tracer left, so it is the run's mean.
    assert int(summary["tracersOut"]) == int(summary["tracersTotal"])
    assert rows["mean residence time [s]"] == [f"{summary['meanResidenceTime']:.1f}", "512.5"]
    assert rows["RT bin 1 (n, left at stop)"][1] == "1.000 (7, 0)"  # no interval: null in the JSON
    assert rows["RT bin 2 (n, left at stop)"][1] == "1.100 [0.900, 1.300] (7, 1)"
    def pm(v, e, scale, digits):
        return f"{v * scale:.{digits}f}" + (f" ± {e * scale:.{digits}f}" if math.isfinite(e) else "")
    for r in summary["regions"]:
        assert "vzStdError" in r and "samples" in r  # every region number carries its error
        assert rows[f"v_z {r['name']} [1e-4 m/s]"] == [pm(r.get("vz", 0.0), r["vzStdError"], 1e4, 2), "-3.00 ± 0.10"]
        assert rows[f"v_x {r['name']} [1e-4 m/s]"] == [pm(r.get("vx", 0.0), r["vxStdError"], 1e4, 2),
                                                       "0.50 ± 0.20"]
    for v in summary["voidages"]:
        assert rows[f"voidage {v['name']} [%]"] == [f"{100 * v['voidage']:.1f} ± {100 * v['stdError']:.1f}",
                                                    "50.0 ± 1.0"]
    for m in summary["massBalance"]:
        assert rows[f"mass balance z = {m['z']:.3g} m"] == [f"{m['relativeError'] * 100:+.1f} %", "+2.0 %"]
    g = study["geometry"]
    phi = summary["massBalance"][0]["expected"] / (g["baffle_speed"] * g["width"] * g["depth"])
    assert rows["solid fraction above the baffle"] == [f"{phi:.3f}", "0.550"]


def test_compare_refuses_a_deck_of_another_time_scale(run_dir, deck, tmp_path):
    other = tmp_path / "other"
    shutil.copytree(deck, other)
    study = json.loads((other / "study.json").read_text())
    study["geometry"]["time_scale"] = 100
    (other / "study.json").write_text(json.dumps(study))
    analysis = tmp_path / "analysis.json"
    analysis.write_text(json.dumps(synthetic_analysis(study)))
    p = script(COMPARE, run_dir, other, "--analysis", analysis, check=False)
    assert p.returncode != 0
    assert "hxdem ran at K = 1500 but the deck's case at K = 100" in p.stderr


def test_analyse_uses_hxdems_window_and_batch_rules():
    """analyse.py's LIGGGHTS side: the same bed surface, batch rule and batch-means errors as the engine
    (BedSurfaceHeight, ErrorBatches, BatchMeansError, RatioBatchMeansError; hand values as in
    tests/engine/analysis_test.cc)."""
    np = pytest.importorskip("numpy", reason="analyse.py needs numpy (Debian: python3-numpy)")
    sys.path.insert(0, os.path.dirname(COMPARE))
    import analyse
    # Three columns of 0.2 m over 0.6 m (0.6 / 0.2 is 3, not 2.999...): tops 0.52, 0.47, 0.55; lowest wins.
    x = np.array([0.05, 0.15, 0.25, 0.45, 0.60, 0.10])
    z = np.array([0.50, 0.30, 0.45, 0.53, 0.10, 0.58])
    assert analyse.bed_surface(x, z, np.full(6, 0.02), 0.6, 0.2) == pytest.approx(0.47)
    assert analyse.bed_surface(x[:1], z[:1], np.full(1, 0.02), 0.6, 0.2) == -math.inf
    tau = 0.04 / 6e-4
    assert [analyse.error_batches(n, t, tau) for n, t in [(47, 465.0), (541, 1080.0), (5, 1080.0), (14, 130.0),
                                                          (1, 1000.0), (40, 3 * tau)]] == [6, 10, 5, 1, 0, 3]
    whole = 10 / 6
    se = math.sqrt(((1.5 - whole) ** 2 + (1.75 - whole) ** 2) / 2)
    assert analyse.ratio_batch_error([1, 2, 3, 4], [1, 1, 2, 2], 2) == pytest.approx(se, rel=1e-12)
    assert analyse.ratio_batch_error([1, 2, 0, 0, 3, 4], [1, 1, 0, 0, 2, 2], 3) == pytest.approx(se, rel=1e-12)
    v = [0.1 * ((3 * k) % 10) for k in range(10)]
    assert analyse.batch_error(v, 10) == pytest.approx(np.std(v, ddof=1) / math.sqrt(10), rel=1e-12)
    assert math.isnan(analyse.batch_error(v, 1))


def test_analyse_measures_areas_outside_the_tubes():
    """analyse.py's area of a region or voidage area: inside the walls less the tubes' cross-sections, as the
    engine's (DiscRectArea: the disc, its halves, a segment r^2 acos(s/r) - s sqrt(r^2 - s^2); a tube that
    only touches a rectangle takes nothing)."""
    pytest.importorskip("numpy", reason="analyse.py needs numpy (Debian: python3-numpy)")
    sys.path.insert(0, os.path.dirname(COMPARE))
    import analyse
    r, big = 0.06, 10.0
    disc = math.pi * r * r
    assert analyse.disc_rect_area(1.2, 0.3, r, (-big, big, -big, big)) == pytest.approx(disc, rel=1e-13)
    assert analyse.disc_rect_area(1.2, 0.3, r, (1.2, big, -big, big)) == pytest.approx(disc / 2, rel=1e-13)
    assert analyse.disc_rect_area(1.2, 0.3, r, (1.2, big, 0.3, big)) == pytest.approx(disc / 4, rel=1e-13)
    s = 0.03
    segment = r * r * math.acos(s / r) - s * math.sqrt(r * r - s * s)
    assert analyse.disc_rect_area(1.2, 0.3, r, (-big, big, 0.3 + s, big)) == pytest.approx(segment, rel=1e-12)
    assert analyse.disc_rect_area(0.0, 0.0, 0.5, (0.5, 1.0, -0.5, 0.5)) == 0.0
    # The paper's FAR about a column of three tubes: 0.2 x 0.81 m less 3 pi r^2 (0.128071 m^2), and a
    # rectangle past the left wall counts from x = 0.
    tubes = [{"x": 1.005, "z": z, "radius": r} for z in (0.135, 0.405, 0.675)]
    far = [{"x0": 0.905, "x1": 1.105, "z0": 0.0, "z1": 0.81}]
    assert analyse.solids_area(far, 3.0, tubes) == pytest.approx(0.2 * 0.81 - 3 * disc, rel=1e-12)
    assert analyse.solids_area([{"x0": -0.1, "x1": 0.08, "z0": 0.0, "z1": 0.81}], 3.0, tubes) == \
        pytest.approx(0.08 * 0.81, rel=1e-15)


def _dump(path, frames, columns, extra=""):
    """A LAMMPS text dump: frames [(step, rows)], as LIGGGHTS writes it (make_deck.py's dump commands)."""
    with open(path, "w") as f:
        for step, rows in frames:
            f.write(f"ITEM: TIMESTEP\n{step}\nITEM: NUMBER OF ATOMS\n{len(rows)}\n"
                    f"ITEM: BOX BOUNDS ff pp ff\n0 0.12\n0 0.1\n-1 1\nITEM: ATOMS {columns} \n")
            for row in rows:
                f.write(" ".join(repr(v) for v in row) + " \n")
        f.write(extra)


def _synthetic_deck(d, margin=0.0, end_fraction=0.3):
    """A bed moving down as one body at u = 0.01 m/s (K = 1, dt = 1 s, one frame a step): spheres of
    d = 0.02 m at x = 0.02, 0.06, 0.10 m (three bed-surface columns of 0.04 m over 0.12 m), layers 0.02 m
    apart, none on a plane at a frame; all.dump every 10 s to 50 s, tracers.dump every 2 s to 40 s."""
    u, r = 0.01, 0.01
    layers = [-0.295 + 0.02 * k for k in range(46)]  # z at t = 0: -0.295 ... 0.605 m
    study = {
        "geometry": {"time_scale": 1, "width": 0.12, "height": 0.2, "depth": 0.1, "baffle_speed": u,
                     "baffle_z0": 0.0},
        "numerics": {"dt": 1.0}, "sizes": [{"diameter": 2 * r}], "materials": {"particle": {"density": 1000.0}},
        "analysis": {"rt_bin_edges": [0.0, 0.06, 0.12], "rt_bin_labels": ["left", "right"],
                     "average_start_fraction": 0.1, "average_end_fraction": end_fraction, "reference_time": 100.0,
                     "flux_planes_z": [0.0, 0.1], "surface_margin": margin,
                     "regions": [{"name": "all", "rects": [{"x0": 0.0, "x1": 0.12, "z0": 0.0, "z1": 0.2}]}],
                     "voidage_areas": [{"name": "all", "rects": [{"x0": 0.0, "x1": 0.12, "z0": 0.0, "z1": 0.2}]}]}}
    (d / "study.json").write_text(json.dumps(study))
    bed = [(x, z) for z in layers for x in (0.02, 0.06, 0.10)]
    _dump(d / "all.dump", [(t, [(i + 1, x, z - u * t, 0.0, -u, r) for i, (x, z) in enumerate(bed)])
                           for t in range(0, 51, 10)], "id x z vx vz radius")
    tracers = [(0.02, 0.05), (0.10, 0.151), (0.06, 0.5)]  # leave at 5 s and 15.1 s; the last stays
    _dump(d / "tracers.dump", [(t, [(i + 1, x, 0.05, z - u * t) for i, (x, z) in enumerate(tracers)])
                               for t in range(0, 41, 2)], "id x y z")
    return u, r


def test_analyse_streams_a_synthetic_deck(tmp_path):
    """analyse.py reads the dumps a frame at a time: on a bed moving as one body the answers are known
    (exit times interpolated between frames, the region speed, the lattice's solid fraction, a zero
    mass-balance error), a frame cut short at the end of a dump is left out, and a frame with another
    atom count is refused."""
    np = pytest.importorskip("numpy", reason="analyse.py needs numpy (Debian: python3-numpy)")
    sys.path.insert(0, os.path.dirname(COMPARE))
    import analyse
    u, r = _synthetic_deck(tmp_path)
    res = analyse.analyse(str(tmp_path))
    exits = [e["time"] for e in res["residence"]]
    assert exits[:2] == pytest.approx([5.0, 15.1], rel=1e-12) and math.isnan(exits[2])
    assert res["tracers"] == {"total": 3, "out": 2, "not_out": 1, "mean_residence_time": pytest.approx(10.05)}
    assert res["discharge_end"] == 40.0  # a tracer left in: the last tracer frame
    assert [b["mean"] for b in res["rt_profile"]] == pytest.approx([5.0 / 10.05, 15.1 / 10.05])
    # Window [10, 30] s of the 100 s reference time: the frames at 10, 20 and 30 s.
    assert res["window"] == [10.0, 30.0] and res["samples"] == 3 and res["particles"] == 138
    (reg,) = res["regions"]
    assert reg["vz"] == pytest.approx(-u, rel=1e-12) and reg["vx"] == 0.0
    # Ten 0.02 m layers of three spheres in 0.12 x 0.2 x 0.1 m, whatever the offset.
    phi = 30 * 4.0 / 3.0 * math.pi * r ** 3 / (0.12 * 0.2 * 0.1)
    assert reg["solid_fraction"] == pytest.approx(phi, rel=1e-9)
    assert res["voidages"][0]["voidage"] == pytest.approx(1.0 - phi, rel=1e-9)
    # Five layers cross each plane every 10 s; the slab under the outlet holds the same lattice.
    for m in res["mass_balance"]:
        assert m["measured"] == pytest.approx(15 * 4.0 / 3.0 * math.pi * r ** 3 / 10.0, rel=1e-12)
        assert m["relative_error"] == pytest.approx(0.0, abs=1e-9)
    # A frame cut short (a dump still being written) changes nothing.
    text = analyse.to_json(res)
    with open(tmp_path / "all.dump", "a") as f:
        f.write("ITEM: TIMESTEP\n60\nITEM: NUMBER OF ATOMS\n138\nITEM: BOX BOUNDS ff pp ff\n0 0.12\n0 0.1\n-1 1\n"
                "ITEM: ATOMS id x z vx vz radius \n1 0.02 -0.8")
    assert analyse.to_json(analyse.analyse(str(tmp_path))) == text
    # The bed surface (top 0.615 - u t) falls below inlet + margin (0.35 m) at 30 s: the window ends there.
    _synthetic_deck(tmp_path, margin=0.15, end_fraction=0.4)
    short = analyse.analyse(str(tmp_path))
    assert short["window"] == [10.0, 30.0] and short["samples"] == 2 and short["surface_below_at"] == 30.0
    assert "shortened" in short["window_note"] and "0.350 m" in short["window_note"]
    # Another atom count in a later frame: refused, saying why.
    dump = (tmp_path / "all.dump").read_text()
    (tmp_path / "all.dump").write_text(dump.replace("TIMESTEP\n10\nITEM: NUMBER OF ATOMS\n138",
                                                    "TIMESTEP\n10\nITEM: NUMBER OF ATOMS\n137"))
    with pytest.raises(SystemExit, match="constant atom count"):
        analyse.analyse(str(tmp_path))
