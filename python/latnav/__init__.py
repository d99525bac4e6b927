"""latnav: lattice planning, cost layers, MaxEnt IOC learning and the simulator, from Python.

The compiled extension ``latnav._latnav`` holds everything; this package re-exports it. See
docs/python.md for the API and an example. latnav's errors (a file that does not exist, a bad
key, a rejected demonstration) raise :class:`latnav.Error`, a RuntimeError subclass whose
message is latnav's own.

    import latnav
    profile = latnav.load_profile("profiles/baseline.yaml")
    stack = latnav.build_stack(profile, map_file="examples/maps/campus.yaml")
    result = stack.plan((2.0, 2.0, 0.0), (20.0, 10.0, 1.57))
    print(result.status, result.cost, result.poses.shape)
"""
import os as _os

from . import _latnav
from ._latnav import *  # noqa: F401,F403  (the extension's public names)
from ._latnav import Error, __version__  # noqa: F401

__all__ = [name for name in dir(_latnav) if not name.startswith("_")] + ["__version__", "resource"]


def _is_share_dir(path):
    return (_os.path.isfile(_os.path.join(path, "profiles", "ioc.yaml"))
            and _os.path.isfile(_os.path.join(path, "sim", "demonstrator.yaml")))


def share_dir():
    """The folder with latnav's profiles/, features/ and sim/demonstrator.yaml: the source tree the
    module was built from, else the share/latnav folder of the prefix it was configured for, else
    share/latnav beside the installed package's own prefix (an install with --prefix elsewhere);
    '' when none has them."""
    root = _latnav.share_dir()
    if root:
        return root
    here = _os.path.dirname(_os.path.abspath(__file__))  # PREFIX/lib/python3.X/dist-packages/latnav
    for _ in range(5):
        here = _os.path.dirname(here)
        candidate = _os.path.join(here, "share", "latnav")
        if _is_share_dir(candidate):
            return candidate
    return ""


def resource(*parts):
    """A path inside latnav's data folder (profiles/, features/, sim/), e.g.
    ``latnav.resource("features", "edge_of_road.yaml")``; raises latnav.Error when the
    folder cannot be found (see share_dir())."""
    root = share_dir()
    if not root:
        raise Error("latnav's data folder (profiles/, features/, sim/demonstrator.yaml) was not found: "
                    "neither the source tree the module was built from nor an installed share/latnav")
    return _os.path.join(root, *parts)
