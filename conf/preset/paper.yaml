# @package _global_
# The full paper Table 1 grids: 75,600 + 15,120 + 119,070 = 209,790 cases. Hours on a cluster
# (see `railsweep plan preset=paper` for the core-hour estimate).
preset:
  name: paper
  description: full Tokunaga et al. 2021 Table 1 grids
