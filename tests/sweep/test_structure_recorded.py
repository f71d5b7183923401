"""The structure model on a real accelerogram loaded through the sweep layer (``sweep.waves``).

Moved from tests/models/test_structure.py: tests/models import only the models layer.
"""

import numpy as np
import pytest

from models.structure import StructureParams, respond
from sweep.waves import WaveSpec, load_wave


def test_linear_psa_psd_within_1pct_of_lsim_recorded_kobe(lsim_reference):
    """FEMA P695 far-field set, Kobe Nishi-Akashi: PSD and PSA within 1 % of scipy's lsim."""
    rec = load_wave(WaveSpec(name="p695-kobe-nishiakashi-000"))
    p = StructureParams(feq=1.5, khy="linear")
    r = respond(p, rec.acc, rec.dt)
    u_ref, _, a_ref = lsim_reference(p, np.asarray(rec.acc), rec.dt)
    assert np.abs(r.disp).max() == pytest.approx(np.abs(u_ref).max(), rel=0.01)
    assert np.abs(r.acc_abs).max() == pytest.approx(np.abs(a_ref).max(), rel=0.01)
