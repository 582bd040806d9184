"""Sphinx extension of the book: start notebook kernels with transport encryption, so they stay quiet.

ipykernel >= 7.4 writes ``[IPKernelApp] WARNING | Kernel is running over TCP
without encryption ...`` to standard error whenever it is started over TCP
without CurveZMQ keys, and MyST-NB starts one kernel per notebook, so the
build output repeated that line for every chapter.  jupyter_client >= 8.10 can
provision the keys itself (``KernelManager.transport_encryption = "auto"``: keys
for kernels whose kernel spec declares ``supported_encryption: curve``, as
ipykernel's does), but its default is ``"disabled"`` and MyST-NB passes no
configuration to the kernel managers it creates.  This extension sets that
default for the build process, where pyzmq supports CurveZMQ.  Older
jupyter_client versions have no such setting (and their kernels no such
warning): then it does nothing.
"""

from __future__ import annotations

from typing import Any


def setup(app: Any) -> dict[str, Any]:
    try:
        import zmq
        from jupyter_client.manager import KernelManager
    except ImportError:
        return {"parallel_read_safe": True}
    trait = getattr(KernelManager, "transport_encryption", None)
    if trait is not None and zmq.has("curve"):
        trait.default_value = "auto"
    return {"parallel_read_safe": True, "parallel_write_safe": True}
