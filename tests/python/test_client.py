"""hxdem.Client against a real hxdemd on a loopback port (port 0: the server
picks one and prints it). A tiny case (0.3 m slab, one tube, K = 1500, as in
tests/client/client_e2e_test.cc) runs in seconds."""
import os
import re
import signal
import subprocess
import sys
import time

import numpy as np
import pytest

import hxdem

HXDEMD = os.environ.get("HXDEMD")
SOURCE = os.environ.get("HXDEM_SOURCE_DIR", os.path.join(os.path.dirname(__file__), "..", ".."))

pytestmark = pytest.mark.skipif(not HXDEMD, reason="HXDEMD names the built hxdemd (ctest sets it)")


def tiny_case(slow=False):
    return {"name": "tiny-slow" if slow else "tiny", "particles": {"diameter": 0.04},
            "exchanger": {"width": 0.3, "height": 0.2, "depth": 0.1, "periodicDepth": True, "fillHeight": 0.45},
            "tubes": [{"x": 0.15, "z": 0.1, "diameter": 0.06}], "timeScale": 1 if slow else 1500,
            "numerics": {"threads": 1}, "settle": {"maxTime": 5, "kePerParticle": 1e-6}, "stop": {"maxPhysicalTime": 2000}}


class Daemon:
    def __init__(self, data_dir, extra=()):
        self.proc = subprocess.Popen([HXDEMD, "--listen", "127.0.0.1:0", "--data-dir", str(data_dir), "--workers",
                                      "1", "--threads", "1", *extra], stdout=subprocess.PIPE,
                                     stderr=subprocess.PIPE, text=True)
        deadline = time.time() + 30
        line = ""
        while time.time() < deadline:
            line = self.proc.stdout.readline()
            m = re.search(r"listening on ([0-9.]+):([0-9]+)", line)
            if m:
                self.address = f"{m.group(1)}:{m.group(2)}"
                return
            if self.proc.poll() is not None:
                break
        self.stop()
        raise RuntimeError(f"hxdemd did not start: {line} {self.proc.stderr.read()}")

    def stop(self):
        if self.proc.poll() is None:
            self.proc.send_signal(signal.SIGTERM)
            try:
                self.proc.wait(15)
            except subprocess.TimeoutExpired:
                self.proc.kill()


@pytest.fixture(scope="module")
def server(tmp_path_factory):
    d = Daemon(tmp_path_factory.mktemp("hxdemd") / "data")
    yield d.address
    d.stop()


@pytest.fixture(scope="module")
def finished(server):
    c = hxdem.Client(server)
    job = c.submit(tiny_case(), labels={"suite": "python"})
    events = list(c.watch(job.id))
    return c, job, events


def test_submit_watch_results_fetch(finished, tmp_path):
    c, job, events = finished
    assert job.id.startswith("j-")
    from hxdem.v1 import service_pb2
    assert isinstance(events[0], service_pb2.Job)
    assert isinstance(events[-1], service_pb2.Job) and events[-1].state == service_pb2.JOB_STATE_SUCCEEDED
    progress = [e for e in events if isinstance(e, service_pb2.Progress)]
    assert progress and all(0.0 <= p.fraction <= 1.0 for p in progress)
    res = c.results(job.id)
    assert res.stats.time_scale == 1500 and res.tracers_out > 0 and len(res.rt_profile) > 0
    path = c.fetch(job.id, str(tmp_path / "tiny.h5"))
    assert not os.path.exists(path + ".part")
    r = hxdem.load(path)
    assert r.case_hash == job.case_hash
    assert r.mean_residence_time == pytest.approx(res.mean_residence_time, rel=1e-12)
    np.testing.assert_allclose(r.regions.vz, [g.vz for g in res.regions], rtol=1e-12)
    assert c.wait(job.id).state == service_pb2.JOB_STATE_SUCCEEDED


def test_results_carry_the_area_notes_as_every_other_output(finished, tmp_path):
    # The tiny bed (0.3 m, one tube at x = 0.15 m) has no room for MFRL and MFRR, and its FAR holds the tube
    # (left out of the area measured): the results say so, the same sentences as the result file and the C++
    # CLI's `hxdem results` under "Left out of the default areas".
    c, job, _ = finished
    notes = list(c.results(job.id).area_notes)
    assert len(notes) == 3 and notes[0].startswith("region FAR about the tube column at x = 0.15 m: the rectangle") \
        and notes[1].startswith("region MFRL not made: no room between the left BL") \
        and notes[2].startswith("region MFRR not made: no room between"), notes
    assert list(hxdem.load(c.fetch(job.id, str(tmp_path / "tiny.h5"))).geometry.area_notes) == notes
    cli = os.environ.get("HXDEM_CLI")
    if cli:
        p = subprocess.run([cli, "--server", c.server, "results", job.id], capture_output=True, text=True,
                           timeout=60)
        assert p.returncode == 0, p.stdout + p.stderr
        lines = p.stdout.splitlines()
        at = lines.index("Left out of the default areas:")
        assert [line.strip() for line in lines[at + 1:at + 1 + len(notes)]] == notes


def test_list_get_and_labels(finished):
    c, job, _ = finished
    ids = [j.id for j in c.list(labels={"suite": "python"})]
    assert ids == [job.id]
    assert list(c.list(labels={"suite": "nobody"})) == []
    assert c.get(job.id).case.name == "tiny"


def test_errors_carry_the_status_and_the_servers_message(server, tmp_path):
    import grpc
    c = hxdem.Client(server)
    bad = tiny_case()
    bad["exchanger"]["width"] = -1
    with pytest.raises(hxdem.ClientError) as e:
        c.submit(bad)
    assert e.value.code == grpc.StatusCode.INVALID_ARGUMENT and "exchanger.width" in e.value.details
    with pytest.raises(hxdem.ClientError) as e:
        c.get("j-0000000000000000")
    assert e.value.code == grpc.StatusCode.NOT_FOUND
    with pytest.raises(ValueError, match="not a valid case"):
        c.submit({"exchanger": {"widht": 1}})
    with pytest.raises(hxdem.ClientError) as e:
        hxdem.Client("127.0.0.1:1", timeout=2).get("j-0000000000000000")
    assert e.value.code == grpc.StatusCode.UNAVAILABLE


def test_cancel_a_running_job(server):
    from hxdem.v1 import service_pb2
    c = hxdem.Client(server)
    job = c.submit(tiny_case(slow=True))
    c.cancel(job.id)
    assert c.wait(job.id).state == service_pb2.JOB_STATE_CANCELLED


def test_a_sweep_is_one_group_cancelled_as_one(server):
    from hxdem.v1 import service_pb2
    c = hxdem.Client(server)
    group = c.submit_sweep(tiny_case(slow=True), {"numerics.seed": [1, 2], "tubes[0].diameter": [0.06, 0.05]})
    assert group.id.startswith("g-") and len(group.members) == 4
    assert [[(v.field, v.value) for v in m.values] for m in group.members][1] == \
        [("numerics.seed", "1"), ("tubes[0].diameter", "0.05")]
    assert c.get(group.members[3].job_id).case.tubes[0].diameter == 0.05
    assert c.group(group.id).id == group.id
    c.cancel_group(group.id)
    assert all(c.wait(m.job_id).state == service_pb2.JOB_STATE_CANCELLED for m in group.members)
    with pytest.raises(hxdem.ClientError, match="variant 2 of 2"):
        c.submit_sweep(tiny_case(), {"timeScale": [1500, 0.5]})


def test_a_token_is_sent_as_bearer(tmp_path):
    import grpc
    data = tmp_path / "data"
    add = subprocess.run([HXDEMD, "token", "add", "alice", "--data-dir", str(data)], capture_output=True,
                         text=True, timeout=30)
    assert add.returncode == 0, add.stderr
    token = add.stdout.strip().split()[-1]
    d = Daemon(data)
    try:
        with pytest.raises(hxdem.ClientError) as e:
            list(hxdem.Client(d.address).list())
        assert e.value.code == grpc.StatusCode.UNAUTHENTICATED
        assert list(hxdem.Client(d.address, token=token).list()) == []
    finally:
        d.stop()


def test_the_example_reproduces_the_rt_figure(finished, tmp_path):
    c, job, _ = finished
    path = c.fetch(job.id, str(tmp_path / "tiny.h5"))
    example = os.path.join(SOURCE, "python", "examples", "rt_profile.py")
    assert sum(1 for line in open(example) if line.strip() and not line.lstrip().startswith("#")) <= 20
    png = str(tmp_path / "rt.png")
    p = subprocess.run([sys.executable, example, path, png], capture_output=True, text=True, timeout=120,
                       env=dict(os.environ, MPLBACKEND="Agg"))
    assert p.returncode == 0, p.stderr
    assert os.path.getsize(png) > 5000


@pytest.mark.skipif(not os.environ.get("HXDEM_CLI"), reason="HXDEM_CLI names the built hxdem (ctest)")
def test_hxdem_report_and_compare_of_server_jobs(finished, server, tmp_path):
    # The C++ CLI fetches the jobs' files (checksum verified) into the output directory first.
    c, job, _ = finished
    cli = os.environ["HXDEM_CLI"]
    out = tmp_path / "report"
    p = subprocess.run([cli, "--server", server, "report", job.id, "--out", str(out)], capture_output=True,
                       text=True, timeout=300)
    assert p.returncode == 0, p.stdout + p.stderr
    assert "sha256" in p.stdout and (out / "report.html").stat().st_size > 10000
    assert hxdem.load(str(out / "results.h5")).case_hash == job.case_hash
    cmp = tmp_path / "cmp"
    p = subprocess.run([cli, "--server", server, "compare", job.id, str(out / "results.h5"), "--out", str(cmp)],
                       capture_output=True, text=True, timeout=300)
    assert p.returncode == 0, p.stdout + p.stderr
    assert (cmp / f"{job.id}.h5").exists() and (cmp / "compare.html").exists()
    p = subprocess.run([cli, "--server", server, "report", "j-0000000000000000", "--out", str(tmp_path / "x")],
                       capture_output=True, text=True, timeout=60)
    assert p.returncode == 6, p.stderr  # unknown job
