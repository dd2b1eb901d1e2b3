"""hxdem.compare on synthetic results that differ in K and in one bin's RT."""
import os
import subprocess

import matplotlib

matplotlib.use("Agg")
import numpy as np  # noqa: E402
import pytest  # noqa: E402
from matplotlib.collections import LineCollection  # noqa: E402

import hxdem  # noqa: E402
import synthetic  # noqa: E402
from hxdem import compare  # noqa: E402


@pytest.fixture(scope="module")
def paths(tmp_path_factory):
    d = tmp_path_factory.mktemp("cmp")
    return [synthetic.write(str(d / "a.h5"), time_scale=1000.0, slow_rt=1.5),
            synthetic.write(str(d / "b.h5"), time_scale=300.0, slow_rt=1.2)]


def test_the_differing_parameter_names_each_curve(paths):
    rs = [hxdem.load(p) for p in paths]
    assert compare.differing_parameters(rs) == ["timeScale"]
    assert compare.curve_labels(rs) == ["timeScale=1000.0", "timeScale=300.0"]
    same = [rs[0], hxdem.load(paths[0])]
    assert compare.curve_labels(same) == ["synthetic #1 (same case)", "synthetic #2 (same case)"]


def test_overlay_plots_each_results_bin_means(paths):
    rs = [hxdem.load(p) for p in paths]
    d = compare.rt_overlay_data(rs)
    fig = compare.draw_rt_overlay(d)
    lines = {c.get_label(): [seg[0][1] for seg in c.get_segments()] for c in fig.axes[0].collections
             if isinstance(c, LineCollection) and not c.get_label().startswith("_")}
    np.testing.assert_array_equal(lines["timeScale=1000.0"], synthetic.expected_bin_means(1.5))
    np.testing.assert_array_equal(lines["timeScale=300.0"], synthetic.expected_bin_means(1.2))


def test_table_side_by_side_with_differences(paths, tmp_path):
    rs = [hxdem.load(p) for p in paths]
    rows = {row["key"]: row for row in compare.comparison_rows(rs)}
    k = rows["time-scale factor K"]
    assert [v["value"] for v in k["values"]] == [1000.0, 300.0] and k["differences"] == [0.0, -700.0]
    rt = rows["RT, largest bin mean"]
    assert [v["value"] for v in rt["values"]] == [1.5, 1.2]
    assert rt["differences"][1] == pytest.approx(-0.3)
    voidage = rows["voidage, below lower tubes"]
    assert voidage["values"][0]["error"] == pytest.approx(2.0)  # the standard error, in %
    out = compare.make_comparison(rs, str(tmp_path / "c"))
    page = open(out["html"], encoding="utf-8").read()
    for ext in ("png", "svg"):
        assert os.path.getsize(tmp_path / "c" / f"rt_profiles.{ext}") > 1000
        assert f"href='rt_profiles.{ext}'" in page
    assert "timeScale=300.0" in page and "−700" not in page and "-700" in page


@pytest.mark.skipif(not os.environ.get("HXDEM_CLI"), reason="HXDEM_CLI names the built hxdem (ctest)")
def test_hxdem_compare_command(paths, tmp_path):
    out = tmp_path / "cli"
    p = subprocess.run([os.environ["HXDEM_CLI"], "compare", *paths, "--out", str(out)], capture_output=True,
                       text=True, timeout=300)
    assert p.returncode == 0, p.stdout + p.stderr
    assert "comparing 2 results (timeScale=1000.0, timeScale=300.0)" in p.stdout
    assert (out / "compare.html").stat().st_size > 10000


def test_given_labels_name_the_curves(paths, tmp_path):
    # hxdem compare --group passes each job's swept values as its curve's name.
    rs = [hxdem.load(p) for p in paths]
    out = compare.make_comparison(rs, str(tmp_path / "g"), ["timeScale=1000", "timeScale=300"])
    assert out["labels"] == ["timeScale=1000", "timeScale=300"]
    assert [c["label"] for c in out["data"]["curves"]] == ["timeScale=1000", "timeScale=300"]
    assert "its values of the swept parameters" in out["figures"][0]["caption"]
    with pytest.raises(ValueError, match="1 labels for 2 results"):
        compare.make_comparison(rs, str(tmp_path / "bad"), ["only one"])
    assert compare.main([*paths, "--out", str(tmp_path / "m"), "--label", "a"]) == 2
    assert compare.main([*paths, "--out", str(tmp_path / "m"), "--label", "a", "--label", "b"]) == 0
