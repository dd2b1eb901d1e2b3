"""hxdem in Python: read a result file, talk to an hxdemd server, make the report.

    import hxdem
    r = hxdem.load("out/quick/results.h5")      # every table and field as numpy arrays with units
    r.fields.vz, r.fields.vz.unit               # (nz, nx) array, "m/s"

    c = hxdem.Client("127.0.0.1:50051")         # needs the generated stubs (build/python)
    job = c.submit("cases/quick.json")
    for event in c.watch(job.id): ...

    python3 -m hxdem.report results.h5 --out report/   # HTML page + every figure as PNG and SVG
"""
import pkgutil

# The gRPC stubs (hxdem.v1.*_pb2) are generated at build time into
# <build>/python/hxdem/v1; this lets them join the package when both
# directories are on sys.path (the CLI and the tests set PYTHONPATH so).
__path__ = pkgutil.extend_path(__path__, __name__)

from .results import Array, Results, load  # noqa: E402

__all__ = ["Array", "Results", "load", "Client", "ClientError"]


def __getattr__(name):
    # The client imports grpc and the stubs; reading a file needs neither.
    if name in ("Client", "ClientError"):
        from . import client
        return getattr(client, name)
    raise AttributeError(f"module 'hxdem' has no attribute '{name}'")
