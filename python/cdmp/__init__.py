"""cdmp: Cartesian DMPs with unit-quaternion orientation, generalized by locally weighted regression.

The same C++ library as the command-line tools (cdmp-fit, cdmp-run, lwr-generalize), with numpy
arrays in and out: for the same inputs and options the results equal the tools' files to the last
bit. Quaternions are (w, x, y, z) unless ``quat_order="xyzw"`` is given; ``qlog``/``qexp`` are
the paper's half-angle maps (Kramberger et al. 2016, Eqs. 8 and 10).

Data: ``read``, ``write``, ``Trajectory``. DMPs: ``fit``, ``CartesianDmp`` (``rollout``,
``to_json``, ``from_json``), ``Runner``, ``read_dmps``, ``write_dmps``, ``dmps_to_json``,
``dmps_from_json``. Generalization: ``Database`` (``generalize``, ``leave_one_out``; time
alignment, GPR and start adaptation by lwr-generalize's option names).
Geometry: ``qlog``, ``qexp``, ``qmul``, ``qconj``, ``distance`` (Eq. 9), ``slerp``.
Errors: ``DataError`` and ``UsageError`` (ValueError), ``IoError`` (OSError), ``NumericalError``.
"""

from ._cdmp import (
    CartesianDmp,
    Database,
    DataError,
    Error,
    IoError,
    NumericalError,
    Runner,
    Trajectory,
    UsageError,
    distance,
    dmps_from_json,
    dmps_to_json,
    fit,
    qconj,
    qexp,
    qlog,
    qmul,
    read,
    read_dmps,
    slerp,
    write,
    write_dmps,
)

__all__ = [
    "CartesianDmp",
    "Database",
    "DataError",
    "Error",
    "IoError",
    "NumericalError",
    "Runner",
    "Trajectory",
    "UsageError",
    "distance",
    "dmps_from_json",
    "dmps_to_json",
    "fit",
    "qconj",
    "qexp",
    "qlog",
    "qmul",
    "read",
    "read_dmps",
    "slerp",
    "write",
    "write_dmps",
]
