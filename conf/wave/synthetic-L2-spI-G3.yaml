# SYNTHETIC, APPROXIMATE: design-type wave, L2 spectrum I (inter-plate (long duration, 80 s)), ground class G3.
# Matched to an approximate target spectrum (models.excitation.L2_SPECTRA) shaped after the
# RTRI 2012 seismic design standard's L2 spectra; NOT an official design wave. Seeded, deterministic.
name: synthetic-L2-spI-G3
seed: 0
dt: 0.01
scale_to_pga: null
