"""A Python client of an hxdemd server (gRPC service hxdem.v1.Simulations).

    c = hxdem.Client("127.0.0.1:50051")             # token="...", ca="ca.pem" for a secured server
    job = c.submit("cases/quick.json", labels={"study": "k"})
    for event in c.watch(job.id):                   # hxdem.v1 Job and Progress messages
        print(event)
    res = c.results(job.id)                         # hxdem.v1.JobResults; res.area_notes: default areas cut or left out
    path = c.fetch(job.id, "quick.h5")              # size and SHA-256 checked
    r = hxdem.load(path)

The messages are the generated protobuf classes (hxdem.v1.service_pb2),
generated into the build tree at build time; put both python/ and
build/python on PYTHONPATH. Errors are ClientError, carrying the gRPC status
code and the server's message (for an invalid case, one line per field).
"""
from __future__ import annotations

import hashlib
import json
import os
import uuid
from typing import Dict, Iterator, Optional, Sequence, Union

try:
    import grpc
    from google.protobuf import json_format

    from hxdem.v1 import case_pb2, service_pb2, service_pb2_grpc
except ImportError as e:  # pragma: no cover - the message is the point
    raise ImportError(
        f"hxdem.Client needs grpc, protobuf and the generated stubs ({e}); install python3-grpcio "
        "python3-protobuf (scripts/setup.sh does), build hxdem, and put python/ and build/python on "
        "PYTHONPATH") from e

JobState = service_pb2.JobState


class ClientError(Exception):
    """A failed call: `code` is the grpc.StatusCode, `details` the server's message."""

    def __init__(self, what: str, code, details: str):
        super().__init__(f"{what}: {details} ({code.name if code else 'error'})")
        self.code, self.details = code, details


TERMINAL = (service_pb2.JOB_STATE_SUCCEEDED, service_pb2.JOB_STATE_FAILED, service_pb2.JOB_STATE_CANCELLED)


class Client:
    def __init__(self, server: str = "127.0.0.1:50051", token: Optional[str] = None, ca: Optional[str] = None,
                 timeout: float = 10.0):
        """`server` HOST:PORT; `token` the bearer token (sent as "authorization: Bearer TOKEN");
        `ca` a PEM file of the CA that signed the server's certificate (TLS); `timeout` for unary calls [s]."""
        self.server, self.timeout = server, timeout
        if ca:
            with open(ca, "rb") as fh:
                creds = grpc.ssl_channel_credentials(root_certificates=fh.read())
            self._channel = grpc.secure_channel(server, creds)
        else:
            self._channel = grpc.insecure_channel(server)
        self._stub = service_pb2_grpc.SimulationsStub(self._channel)
        self._metadata = (("authorization", f"Bearer {token}"),) if token else ()

    def close(self):
        self._channel.close()

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()

    def _call(self, what, method, request):
        try:
            return method(request, timeout=self.timeout, metadata=self._metadata, wait_for_ready=False)
        except grpc.RpcError as e:
            raise ClientError(what, e.code(), e.details()) from None

    # ----------------------------------------------------------------- jobs

    @staticmethod
    def case_message(case: Union[str, os.PathLike, dict, "case_pb2.Case"]) -> "case_pb2.Case":
        """A Case from a case file path, a dict (protobuf JSON), JSON text or a Case."""
        if isinstance(case, case_pb2.Case):
            return case
        if isinstance(case, dict):
            text = json.dumps(case)
        elif isinstance(case, (str, os.PathLike)) and os.path.exists(case):
            with open(case, encoding="utf-8") as fh:
                text = fh.read()
        elif isinstance(case, str) and case.lstrip().startswith("{"):
            text = case
        else:
            raise ValueError(f"case {case!r}: not a file, a dict, JSON text or a hxdem.v1.Case")
        try:
            return json_format.Parse(text, case_pb2.Case())
        except json_format.ParseError as e:
            raise ValueError(f"case {case if not isinstance(case, dict) else '(dict)'} is not a valid case: {e}") \
                from None

    def submit(self, case, labels: Optional[Dict[str, str]] = None, priority: int = 0,
               request_id: Optional[str] = None) -> "service_pb2.Job":
        """Queues a job; returns it (job.id). A fresh request id makes a retry of this call safe."""
        req = service_pb2.SubmitJobRequest(case=self.case_message(case), labels=labels or {}, priority=priority,
                                           request_id=request_id or uuid.uuid4().hex)
        return self._call("submit", self._stub.SubmitJob, req)

    def submit_sweep(self, case, sweep: Dict[str, Sequence], labels: Optional[Dict[str, str]] = None,
                     priority: int = 0, request_id: Optional[str] = None) -> "service_pb2.JobGroup":
        """Queues one job per combination of the swept values as one group; returns it (group.id,
        group.members[i].job_id and .values). `sweep` maps case fields (dotted JSON names, e.g.
        "timeScale", "tubeGrid.diameter") to their values, in order: the last field varies fastest.
        Values are sent as text (str(v)); the server parses them as the field's type."""
        axes = [service_pb2.SweepAxis(field=field, values=[v if isinstance(v, str) else json.dumps(v)
                                                           for v in values])
                for field, values in sweep.items()]
        req = service_pb2.SubmitSweepRequest(case=self.case_message(case), axes=axes, labels=labels or {},
                                             priority=priority, request_id=request_id or uuid.uuid4().hex)
        return self._call("submit sweep", self._stub.SubmitSweep, req)

    def group(self, group_id: str) -> "service_pb2.JobGroup":
        """The group with every member job as it is now."""
        return self._call(f"group {group_id}", self._stub.GetGroup, service_pb2.GetGroupRequest(group_id=group_id))

    def cancel_group(self, group_id: str) -> "service_pb2.JobGroup":
        return self._call(f"cancel group {group_id}", self._stub.CancelGroup,
                          service_pb2.CancelGroupRequest(group_id=group_id))

    def get(self, job_id: str) -> "service_pb2.Job":
        return self._call(f"job {job_id}", self._stub.GetJob, service_pb2.GetJobRequest(job_id=job_id))

    def list(self, state: Optional[int] = None, labels: Optional[Dict[str, str]] = None) -> Iterator:
        """Every job (newest first), following the pages."""
        token = ""
        while True:
            resp = self._call("list", self._stub.ListJobs,
                              service_pb2.ListJobsRequest(state=state or 0, labels=labels or {}, page_token=token))
            yield from resp.jobs
            token = resp.next_page_token
            if not token:
                return

    def cancel(self, job_id: str) -> "service_pb2.Job":
        return self._call(f"cancel {job_id}", self._stub.CancelJob, service_pb2.CancelJobRequest(job_id=job_id))

    def watch(self, job_id: str) -> Iterator:
        """Yields the job's events until it ends: a Job first, Progress messages while it runs, the
        terminal Job last (JobEvent.job or .progress, whichever the server sent)."""
        try:
            for event in self._stub.WatchJob(service_pb2.WatchJobRequest(job_id=job_id), metadata=self._metadata):
                yield getattr(event, event.WhichOneof("event"))
        except grpc.RpcError as e:
            raise ClientError(f"watch {job_id}", e.code(), e.details()) from None

    def wait(self, job_id: str) -> "service_pb2.Job":
        """Follows the job to its end and returns the terminal Job."""
        last = None
        for event in self.watch(job_id):
            if isinstance(event, service_pb2.Job):
                last = event
        if last is None or last.state not in TERMINAL:
            last = self.get(job_id)
        return last

    # -------------------------------------------------------------- results

    def results(self, job_id: str) -> "service_pb2.JobResults":
        """The tables of a SUCCEEDED job (FAILED_PRECONDITION otherwise), and `area_notes`: the default
        regions and voidage areas the run left out or cut (at a wall, the bed's bottom, midway between close
        tubes), one sentence each, the lines `hxdem results` prints under "Left out of the default areas"."""
        return self._call(f"results of {job_id}", self._stub.GetResults, service_pb2.GetResultsRequest(job_id=job_id))

    def fetch(self, job_id: str, path: str) -> str:
        """Downloads the job's HDF5 file to `path` (via path + ".part"), checking the size and the
        SHA-256 the server announced; returns `path`. On any failure no file is left."""
        part = path + ".part"
        size, sha, written, digest = None, None, 0, hashlib.sha256()
        try:
            with open(part, "wb") as out:
                for chunk in self._stub.DownloadArtifact(service_pb2.DownloadArtifactRequest(job_id=job_id),
                                                         metadata=self._metadata):
                    if size is None:
                        size, sha = chunk.total_size, chunk.sha256.lower()
                    if chunk.offset != written:
                        raise ClientError(f"fetch {job_id}", None,
                                          f"chunk at byte {chunk.offset} where {written} was due; fetch again")
                    out.write(chunk.data)
                    digest.update(chunk.data)
                    written += len(chunk.data)
            if size is None:
                raise ClientError(f"fetch {job_id}", None, "the server sent no data")
            if written != size:
                raise ClientError(f"fetch {job_id}", None, f"got {written} of {size} bytes; fetch again")
            if digest.hexdigest() != sha:
                raise ClientError(f"fetch {job_id}", None,
                                  f"SHA-256 {digest.hexdigest()}, the server announced {sha}; fetch again")
            os.replace(part, path)
            return path
        except grpc.RpcError as e:
            raise ClientError(f"fetch {job_id}", e.code(), e.details()) from None
        finally:
            if os.path.exists(part):
                os.remove(part)
