"""The report's figure data on a synthetic result with a known answer: RT 1 in
every bin but one, a uniform velocity field. Checked on the data functions
and on what the draw functions handed to matplotlib (the artists), not on
pixels."""
import math
import os

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pytest  # noqa: E402
from matplotlib.collections import LineCollection  # noqa: E402
from matplotlib.quiver import Quiver  # noqa: E402

import hxdem  # noqa: E402
import synthetic  # noqa: E402
from hxdem import figures, report  # noqa: E402


@pytest.fixture(scope="module")
def r(tmp_path_factory):
    return hxdem.load(synthetic.write(str(tmp_path_factory.mktemp("syn") / "results.h5")))


def test_rt_profile_bins_equal_the_input(r):
    d = figures.rt_profile_data(r)
    np.testing.assert_array_equal(d["bin_mean"], synthetic.expected_bin_means())
    np.testing.assert_array_equal(d["bin_x0"], synthetic.EDGES[:-1])
    # The interval is the stored one, not re-estimated from the tracers (which
    # all share one RT per bin and would give a zero-width interval).
    lo, hi = synthetic.stored_ci()
    assert d["ci_stored"]
    np.testing.assert_array_equal(d["ci_low"], lo)
    np.testing.assert_array_equal(d["ci_high"], hi)
    np.testing.assert_array_equal(d["bin_censored"], synthetic.CENSORED)
    np.testing.assert_array_equal(d["mean_censored_at_stop"], synthetic.MEAN_CENSORED_AT_STOP)
    assert sorted(d["censored_x0"]) == [0.45, 0.55]
    assert d["rt"].size == 5 * synthetic.PER_BIN
    slow = (d["x0"] >= synthetic.EDGES[synthetic.SLOW_BIN]) & (d["x0"] < synthetic.EDGES[synthetic.SLOW_BIN + 1])
    assert np.all(d["rt"][slow] == synthetic.SLOW_RT) and np.all(d["rt"][~slow] == 1.0)


def _error_bar_ends(ax, label):
    """The (low, high) ends of each error bar of the container labelled `label`."""
    bars = [c for c in ax.containers if c.get_label() == label][0]
    segments = bars.lines[2][0].get_segments()
    return np.array([s[0][1] for s in segments]), np.array([s[1][1] for s in segments])


def test_rt_profile_plots_those_numbers(r):
    d = figures.rt_profile_data(r)
    fig = figures.draw_rt_profile(d)
    ax = fig.axes[0]
    tracers = [l for l in ax.lines if l.get_label() == "tracer"][0]
    np.testing.assert_array_equal(tracers.get_ydata(), d["rt"])
    censored = [l for l in ax.lines if l.get_label().startswith("did not leave")][0]
    np.testing.assert_array_equal(censored.get_xdata(), d["censored_x0"])
    bins = [c for c in ax.collections if isinstance(c, LineCollection) and c.get_label() == "bin mean"][0]
    heights = [seg[0][1] for seg in bins.get_segments()]
    np.testing.assert_array_equal(heights, synthetic.expected_bin_means())
    # The plotted interval is the stored bootstrap interval, to rounding.
    low, high = _error_bar_ends(ax, "95 % bootstrap CI of the mean")
    lo, hi = synthetic.stored_ci()
    np.testing.assert_allclose(low, lo, rtol=0, atol=1e-12)
    np.testing.assert_allclose(high, hi, rtol=0, atol=1e-12)
    # The censored bin's lower-bound mean is drawn over that bin only, and its
    # count is written on it.
    bound = [c for c in ax.collections if isinstance(c, LineCollection) and c.get_label().startswith("mean with")]
    (seg,) = bound[0].get_segments()
    assert (seg[0][0], seg[1][0]) == (0.4, 0.6) and seg[0][1] == 1.3
    texts = [t.get_text() for t in ax.texts]
    assert texts.count("n=6") == 4 and "n=6\n2 censored" in texts
    plt.close(fig)


def test_a_file_without_stored_intervals_draws_none(tmp_path):
    old = hxdem.load(synthetic.write(str(tmp_path / "old.h5"), stored_intervals=False))
    d = figures.rt_profile_data(old)
    assert not d["ci_stored"] and np.all(np.isnan(d["ci_low"]))
    # Censored tracers are then counted from the tracers that did not leave.
    np.testing.assert_array_equal(d["bin_censored"], synthetic.CENSORED)
    fig = figures.draw_rt_profile(d)
    assert not [c for c in fig.axes[0].containers if "CI" in str(c.get_label())]
    assert "no stored CI" in fig.axes[0].get_title()
    plt.close(fig)


def test_uniform_velocity_field_gives_equal_arrows(r):
    d = figures.velocity_data(r)
    u, w = synthetic.VX / 1e-4, synthetic.VZ / 1e-4
    np.testing.assert_allclose(d["arrow_u"], u)
    np.testing.assert_allclose(d["arrow_w"], w)
    np.testing.assert_allclose(d["speed"], math.hypot(u, w))
    assert d["scale_arrow"] == 5.0  # 1, 2 or 5 x 10^k nearest the 75th percentile speed (6.0)
    fig = figures.draw_velocity(d)
    q = [c for c in fig.axes[0].collections if isinstance(c, Quiver)][0]
    np.testing.assert_allclose(q.U, u)
    np.testing.assert_allclose(q.V, w)
    assert q.N == synthetic.NX * synthetic.NZ
    plt.close(fig)


def test_vx_map_is_the_input_field(r):
    d = figures.vx_data(r)
    np.testing.assert_allclose(d["vx"], synthetic.VX / 1e-4)
    np.testing.assert_allclose(d["x_edges"], np.arange(synthetic.NX + 1) * synthetic.DX)


def test_flow_pattern_separates_tracers_and_bulk(r):
    d = figures.flow_pattern_data(r)
    assert [f["time"] for f in d["frames"]] == [0.0, 400.0, 800.0]
    n = 5 * synthetic.PER_BIN + 2
    assert [len(f["tracer_xz"]) for f in d["frames"]] == [n, n, n - 2]  # two had left
    assert all(len(f["bulk_xz"]) == 20 for f in d["frames"])
    np.testing.assert_allclose(d["frames"][1]["tracer_xz"][:, 1], 0.48)


def test_regions_voidage_and_mass_balance_data(r):
    reg = figures.regions_data(r)
    assert reg["slow"].sum() == 1 and reg["slow"][4, 5] == 1
    v = figures.voidage_data(r)
    np.testing.assert_array_equal(v["voidage"], [0.7, 0.42])
    np.testing.assert_array_equal(v["std_error"], [0.02, 0.005])
    assert v["paper"] is None  # not the paper case
    mb = figures.mass_balance_data(r)
    assert mb["series"]["measured"].shape == (3, 2)
    assert mb["exponent"] == -6
    t = figures.trajectories_data(r)
    np.testing.assert_array_equal(t["paths"][0]["z"], [0.79, 0.7, 0.6])


def test_summary_table_has_run_and_physics_rows(r):
    rows = {row["quantity"]: row for row in report.summary_rows(r)}
    assert rows["time-scale factor K"]["value"] == synthetic.K
    assert rows["particles"]["value"] == 5 * synthetic.PER_BIN + 2 + 20
    assert rows["case hash"]["text"] == "0123abcd"
    assert rows["engine version"]["text"] == "hxdem-engine test"
    assert rows["MFRL: downward speed -v_z"]["value"] == pytest.approx(6.5)
    assert rows["RT, largest bin mean (No. 4)"]["value"] == synthetic.SLOW_RT
    assert rows["voidage, below lower tubes"]["value"] == pytest.approx(70.0)
    assert all(row["paper"] is None for row in rows.values())


def test_region_rows_carry_their_standard_errors(r, tmp_path):
    # The stored batch-means errors, in the rows' units (1e-4 m/s); NaN (too
    # few batches) gives no error, and the page prints "mean ± error".
    rows = {row["quantity"]: row for row in report.summary_rows(r)}
    assert rows["MFRL: downward speed -v_z"]["error"] == pytest.approx(0.21)
    assert report._cell(rows["MFRL: downward speed -v_z"]) == "6.5 ± 0.21"
    assert rows["BL: horizontal v_x"]["error"] == pytest.approx(0.05)
    assert rows["FAR: solid fraction"]["value"] == pytest.approx(synthetic.PHI)
    assert report._cell(rows["FAR: solid fraction"]) == "0.6 ± 0.002"
    assert rows["MFRR: downward speed -v_z"]["error"] is None
    assert report._cell(rows["MFRR: downward speed -v_z"]) == "6.5"
    html = report.summary_html(report.summary_rows(r), with_paper=False)
    assert "6.5 ± 0.21" in html and "0.6 ± 0.004" in html
    # A file from before the errors: the means alone, never a made-up ± 0.
    old = hxdem.load(synthetic.write(str(tmp_path / "old.h5"), region_errors=False))
    assert "vz_std_error" not in old.regions
    rows = {row["quantity"]: row for row in report.summary_rows(old)}
    assert rows["MFRL: downward speed -v_z"]["error"] is None
    assert report._cell(rows["MFRL: downward speed -v_z"]) == "6.5"


def test_paper_case_shows_the_papers_numbers(tmp_path):
    r = hxdem.load(synthetic.write(str(tmp_path / "p.h5"), name="paper"))
    rows = {row["quantity"]: row for row in report.summary_rows(r)}
    assert rows["MFRL: downward speed -v_z"]["paper"] == pytest.approx(6.3)
    assert rows["voidage, below lower tubes"]["paper"] == pytest.approx(59.4)
    assert rows["RT, largest bin mean (No. 4)"]["paper"] == 1.11
    assert figures.voidage_data(r)["paper"] == [0.594, 0.436]


def test_report_writes_every_figure_and_the_page_references_each(r, tmp_path):
    out = report.make_report(r, str(tmp_path / "rep"))
    html = open(out["html"], encoding="utf-8").read()
    assert [f["name"] for f in out["figures"]] == figures.figure_names()
    for name in figures.figure_names():
        for ext in ("png", "svg"):
            path = tmp_path / "rep" / f"{name}.{ext}"
            assert path.stat().st_size > 1000, path
            assert f"href='{name}.{ext}'" in html
        assert f"alt='{name}'" in html
    assert "0123abcd" in html and "data-images" in html


def test_command_line_errors_are_clear(tmp_path, capsys):
    assert report.main([str(tmp_path / "nothing.h5"), "--out", str(tmp_path / "o")]) == 2
    assert "no such file" in capsys.readouterr().err
    assert not os.path.exists(tmp_path / "o")


def test_mass_balance_running_mean_keeps_a_constant_series(tmp_path):
    import h5py
    path = synthetic.write(str(tmp_path / "c.h5"))
    with h5py.File(path, "a") as f:
        for p in ("time", "measured", "expected"):
            del f[f"/mass_balance/series/{p}"]
        f["/mass_balance/series/time"] = np.arange(1.0, 201.0)
        f["/mass_balance/series/measured"] = np.full((200, 2), 3.0e-5)
        f["/mass_balance/series/expected"] = np.full(200, 3.0e-5)
    mb = figures.mass_balance_data(hxdem.load(path))
    assert mb["series"]["span"] == 5
    np.testing.assert_allclose(mb["series"]["smoothed"], 3.0e-5)


def test_markdown_fragment_links_every_figure_and_the_summary(r, tmp_path):
    # What scripts/report-figures.sh splices into docs/reproduction.md.
    out = report.make_report(r, str(tmp_path / "rep"))
    md = report.markdown(r, out, "figures/syn/")
    for name, *_ in figures.FIGURES:
        assert f"![{name}](figures/syn/{name}.png)" in md
    assert "| quantity | unit | hxdem |" in md and "| paper |" not in md  # not the paper case
    assert "| mean residence time, physical | s | 1000 |" in md
    assert report.main([r.path, "--out", str(tmp_path / "cli"), "--markdown", str(tmp_path / "f.md"),
                        "--image-prefix", "x/"]) == 0
    assert "![rt_profile](x/rt_profile.png)" in open(tmp_path / "f.md", encoding="utf-8").read()


def test_paper_voidage_found_for_names_qualified_with_area_numbers():
    # The paper case's engine names the areas "below lower tubes (areas 3-4)";
    # the lookup must not depend on that qualifier (it did: the paper case's
    # table showed "—" for the paper's 59.4 % and 53.6 %).
    from hxdem import paper
    assert paper.voidage_of("below lower tubes (areas 3-4)") == pytest.approx(0.594)
    assert paper.voidage_of("beside lower tubes (areas 1-2)") == pytest.approx(0.536)
    assert paper.voidage_of("major flow regions") == pytest.approx(0.436)
    assert paper.voidage_of("somewhere else") is None


def test_the_report_says_which_default_areas_were_left_out(tmp_path):
    # /geometry/area_notes as hxdem-run writes it for a narrow bed: the page
    # lists each note; a file without them (the synthetic one) lists none.
    import h5py
    path = synthetic.write(str(tmp_path / "n.h5"))
    note = ("region MFRL not made: no room between the left BL (to x = 0.08 m) and the FAR about the tube "
            "column at x = 0.15 m (from x = 0.08 m)")
    with h5py.File(path, "a") as f:
        f.create_dataset("/geometry/area_notes", data=[note], dtype=h5py.string_dtype())
    r = hxdem.load(path)
    assert r.geometry.area_notes == (note,)
    page = open(report.make_report(r, str(tmp_path / "rep"))["html"], encoding="utf-8").read()
    assert "Left out of the default areas:" in page and "<li>region MFRL not made: no room between" in page
    plain = hxdem.load(synthetic.write(str(tmp_path / "plain.h5")))
    assert plain.geometry.area_notes == ()
