# An accelerogram read from a file: set wave.path=<file> (and wave.format=knet|at2|text,
# wave.units=m/s2|gal|g for two-column text) on the command line; loading without a path fails.
name: file
path: null
format: text
units: m/s2
scale_to_pga: null
