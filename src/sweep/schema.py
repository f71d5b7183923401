"""The result schema shared by every layer of ``sweep``: status codes, variable names, units.

A leaf module (imports nothing from ``sweep``): the case runner, the search, the stores and the
analysis all read the same names from here, so a variable is named and documented once.

Status codes of the per-case ``status`` array::

    0 missing   not run yet (resume runs these)
    1 ok        ran; outputs valid
    2 unstable  the integrator reported an unstable run (reason in <study>.reasons.jsonl)
    3 failed    building or running the case raised (reason in <study>.reasons.jsonl)
    4 skipped   not run: the adaptive search did not need it
    5 absent    not a case (padding, e.g. steps beyond a sine ladder)
"""

from __future__ import annotations

MISSING, OK, UNSTABLE, FAILED, SKIPPED, ABSENT = 0, 1, 2, 3, 4, 5
STATUS_NAMES: dict[int, str] = {MISSING: "missing", OK: "ok", UNSTABLE: "unstable",
                                FAILED: "failed", SKIPPED: "skipped", ABSENT: "absent"}
DONE_CODES: tuple[int, ...] = (OK, UNSTABLE, FAILED, SKIPPED, ABSENT)

# per-case float outputs, in store order (derailed and status are separate)
FLOAT_VARS: tuple[str, ...] = ("t_derail", "max_lateral", "max_lift", "psa", "psa_rel", "psv",
                               "psd", "si", "fs", "teq_prime", "residual", "x_derail",
                               "derail_wheelset", "wall_time")

# per-case variables: name -> (units, long_name)
VARIABLES: dict[str, tuple[str, str]] = {
    "derailed": ("1", "derailment (lateral wheel-rail displacement beyond the limit)"),
    "t_derail": ("s", "time of derailment (NaN if none)"),
    "max_lateral": ("m", "maximum |lateral wheel-rail relative displacement|"),
    "max_lift": ("m", "maximum wheel lift"),
    "psa": ("m/s^2", "peak absolute structure-top acceleration PSA"),
    "psa_rel": ("m/s^2", "peak structure-top acceleration relative to the base"),
    "psv": ("m/s", "peak structure-top velocity relative to the base PSV"),
    "psd": ("m", "peak structure-top displacement relative to the base PSD"),
    "si": ("m/s", "SI value of the structure-top acceleration"),
    "fs": ("Hz", "predominant frequency of the structure-top acceleration"),
    "teq_prime": ("s", "equivalent period T'eq = 2 pi sqrt(PSD/PSA)"),
    "residual": ("m", "residual structure displacement"),
    "x_derail": ("m", "position along the track (line chainage) of the derailing wheelset "
                 "(NaN if none)"),
    "derail_wheelset": ("1", "index of the wheelset that derailed first, 0..3 in the order of "
                        "the vehicle model's wheelsets (NaN if none)"),
    "wall_time": ("s", "wall-clock time of the case"),
    "status": ("1", "case status"),
}
# per-line variables (over every dim but the line dim)
LINE_VARIABLES: dict[str, tuple[str, str]] = {
    "limit_index": ("1", "index along the line of the smallest derailing case (-1: none)"),
    "monotone": ("1", "the evaluated cases of the line are consistent with a monotone limit"),
}

# per-case index into the store attrs ``model_versions`` (the models source hash of each case)
MODEL_VERSION = "model_version"
MODEL_VERSION_ATTRS: dict[str, str] = {
    "units": "1", "long_name": "index into the attrs model_versions of the models code version "
    "that computed the case"}
# per-case index into the store attrs ``compile_targets`` (the Numba CPU target of each case)
COMPILE_TARGET = "compile_target"
COMPILE_TARGET_ATTRS: dict[str, str] = {
    "units": "1", "long_name": "index into the attrs compile_targets of the Numba CPU target "
    "the case's kernels were compiled for"}
# the target entry of cases written before stores recorded it (issue 20)
UNKNOWN_TARGET = ('{"cpu_name": "unknown", "cpu_features": "", '
                  '"note": "written before stores recorded compile targets"}')

# attrs of the dimension coordinates; (study, dim) entries override the plain dim entry
COORD_ATTRS: dict = {
    "vehicle": {"units": "1", "long_name": "vehicle type"},
    "khy": {"units": "1", "long_name": "yield seismic coefficient (inf: linear structure)"},
    "feq": {"units": "Hz", "long_name": "yield natural frequency 1/Teq"},
    "wave": {"units": "1", "long_name": "input wave"},
    "step": {"units": "1", "long_name": "amplitude ladder step"},
    "speed": {"units": "m/s", "long_name": "train speed"},
    "shape": {"units": "1", "long_name": "track shape"},
    "angle": {"units": "rad", "long_name": "angular rotation at the structure boundary"},
    "frequency": {"units": "Hz", "long_name": "sine excitation frequency"},
    "phase": {"units": "rad", "long_name": "sine phase at which the first kink is crossed"},
}
