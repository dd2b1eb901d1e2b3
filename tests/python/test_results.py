"""hxdem.load on synthetic result files: arrays, units, geometry, errors."""
import h5py
import numpy as np
import pytest

import hxdem
import synthetic


@pytest.fixture()
def h5(tmp_path):
    return synthetic.write(str(tmp_path / "results.h5"))


def test_tables_and_fields_come_with_units(h5):
    r = hxdem.load(h5)
    assert r.format_version == 2
    assert r.time_scale == synthetic.K
    assert r.case_hash == "0123abcd"
    assert r.name == "synthetic" and not r.is_paper_case
    assert r.fields.vz.shape == (synthetic.NZ, synthetic.NX)
    assert r.fields.vz.unit == "m/s" and r.fields.x.unit == "m" and r.fields.solid_fraction.unit == "1"
    np.testing.assert_array_equal(r.fields.vz, synthetic.VZ)
    assert r.residence.x0.unit == "m" and r.residence.time.unit == "s"
    assert len(r.residence) == 5 * synthetic.PER_BIN + 2
    assert list(r.rt_profile.label) == [f"No. {b}" for b in range(1, 6)]
    np.testing.assert_array_equal(r.rt_profile.mean, synthetic.expected_bin_means())
    assert list(r.regions.name) == ["BL", "MFRL", "FAR", "MFRR"] and r.regions.area.unit == "m^2"
    assert r.mass_balance.measured.unit == "m^3/s"
    assert r.mass_balance_series.measured.shape == (3, 2)
    assert r.tracers.position.shape == (3, len(r.residence), 3)
    assert r.bed.position.shape[1] == len(r.residence) + 20
    assert [t.id for t in r.trajectories] == [102]
    assert r.trajectories[0].position.unit == "m"
    assert r.run["particles"] == len(r.residence) + 20 and r.run["wall_seconds"] == 12.5
    assert r.units["/fields/vx"] == "m/s"
    # Slicing keeps the unit.
    assert r.fields.vx[0].unit == "m/s"


def test_geometry_tubes_and_areas(h5):
    g = hxdem.load(h5).geometry
    assert (g.width, g.height, g.depth) == (synthetic.WIDTH, synthetic.HEIGHT, synthetic.DEPTH)
    assert list(g.tubes.x) == [synthetic.TUBE[0]] and list(g.tubes.radius) == [synthetic.TUBE[2]]
    assert g.regions["BL"] == [(0.0, 0.08, 0.0, 0.8), (0.92, 1.0, 0.0, 0.8)]
    assert list(g.voidage_areas) == ["below lower tubes", "major flow regions"]
    assert g.slow_cell_threshold == 0.1


def test_a_directory_means_its_results_h5(h5, tmp_path):
    assert hxdem.load(str(tmp_path)).path == h5


def test_format_1_files_load_without_the_version_2_parts(tmp_path):
    r = hxdem.load(synthetic.write(str(tmp_path / "v1.h5"), format_version=1))
    assert r.format_version == 1
    assert r.mass_balance_series is None and r.geometry.regions is None
    # Tubes from the case in the file, walls from /run.
    assert list(r.geometry.tubes.x) == [synthetic.TUBE[0]] and list(r.geometry.tubes.radius) == [synthetic.TUBE[2]]
    assert r.geometry.width == synthetic.WIDTH


def test_bad_files_are_named_with_what_is_wrong(tmp_path):
    with pytest.raises(hxdem.results.ResultsError, match="no such file"):
        hxdem.load(str(tmp_path / "missing.h5"))
    text = tmp_path / "text.h5"
    text.write_text("not hdf5")
    with pytest.raises(hxdem.results.ResultsError, match="not an HDF5 file"):
        hxdem.load(str(text))
    other = tmp_path / "other.h5"
    with h5py.File(other, "w") as f:
        f.attrs["format"] = "something-else"
    with pytest.raises(hxdem.results.ResultsError, match="not an hxdem result file"):
        hxdem.load(str(other))
    future = tmp_path / "future.h5"
    synthetic.write(str(future))
    with h5py.File(future, "a") as f:
        f.attrs["format_version"] = np.int64(99)
    with pytest.raises(hxdem.results.ResultsError, match="version 99"):
        hxdem.load(str(future))
